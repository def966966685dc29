// The ICP cost functor (matching/icp_cost.h): zero residual at the true pose,
// analytic Jacobian equal to central differences on the quaternion manifold.
#include "matching/icp_cost.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <random>

namespace pickcell {
namespace {

class IcpCostTest : public ::testing::Test {
  protected:
    void SetUp() override {
        std::mt19937 rng(7);
        std::uniform_real_distribution<double> u(-20.0, 20.0);
        q_true = Eigen::Quaterniond(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, -2, 3).normalized()));
        t_true = Eigen::Vector3d(12.0, -4.0, 30.0);
        for (int i = 0; i < 50; ++i) {
            Correspondence c;
            c.a = Eigen::Vector3d(u(rng), u(rng), u(rng) / 4);
            c.b = q_true * c.a + t_true;
            c.u = Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized();
            c.s = 0.5 + 0.01 * i;
            corr.push_back(c);
        }
    }
    std::vector<double> evaluate(const double* q, const double* t, double* jq, double* jt) const {
        IcpCost cost(&corr);
        std::vector<double> r(corr.size());
        const double* x[2] = {q, t};
        double* j[2] = {jq, jt};
        EXPECT_TRUE(cost.Evaluate(x, r.data(), jq ? j : nullptr));
        return r;
    }
    Eigen::Quaterniond q_true;
    Eigen::Vector3d t_true;
    std::vector<Correspondence> corr;
};

TEST_F(IcpCostTest, ZeroResidualAtTruePose) {
    const double q[4] = {q_true.x(), q_true.y(), q_true.z(), q_true.w()};
    for (double r : evaluate(q, t_true.data(), nullptr, nullptr)) EXPECT_NEAR(r, 0.0, 1e-12);
}

TEST_F(IcpCostTest, ResidualIsWeightedPointToPlaneDistance) {
    const double q[4] = {q_true.x(), q_true.y(), q_true.z(), q_true.w()};
    const Eigen::Vector3d t = t_true + Eigen::Vector3d(0.1, -0.2, 0.3);
    const std::vector<double> r = evaluate(q, t.data(), nullptr, nullptr);
    for (std::size_t i = 0; i < corr.size(); ++i) {
        EXPECT_NEAR(r[i], corr[i].s * corr[i].u.dot(Eigen::Vector3d(0.1, -0.2, 0.3)), 1e-12);
    }
}

TEST_F(IcpCostTest, JacobianMatchesCentralDifferencesOnTheManifold) {
    // Away from the optimum, so that second-order terms are exercised.
    const Eigen::Quaterniond q0 = q_true * Eigen::Quaterniond(Eigen::AngleAxisd(
                                               0.2, Eigen::Vector3d(0.3, 1, -0.5).normalized()));
    const double q[4] = {q0.x(), q0.y(), q0.z(), q0.w()};
    const Eigen::Vector3d t = t_true + Eigen::Vector3d(1.0, 2.0, -1.5);
    const int n = static_cast<int>(corr.size());
    Eigen::Matrix<double, Eigen::Dynamic, 4, Eigen::RowMajor> jq(n, 4);
    Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor> jt(n, 3);
    evaluate(q, t.data(), jq.data(), jt.data());

    ceres::EigenQuaternionManifold manifold;
    Eigen::Matrix<double, 4, 3, Eigen::RowMajor> plus;
    manifold.PlusJacobian(q, plus.data());
    const Eigen::MatrixXd tangent = jq * plus;  // what the solver uses
    const double h = 1e-6;
    for (int k = 0; k < 3; ++k) {
        double d[3] = {0, 0, 0}, qp[4], qm[4];
        d[k] = h;
        manifold.Plus(q, d, qp);
        d[k] = -h;
        manifold.Plus(q, d, qm);
        const std::vector<double> rp = evaluate(qp, t.data(), nullptr, nullptr);
        const std::vector<double> rm = evaluate(qm, t.data(), nullptr, nullptr);
        for (int i = 0; i < n; ++i) {
            EXPECT_NEAR(tangent(i, k), (rp[i] - rm[i]) / (2 * h), 1e-6)
                << "row " << i << " dof " << k;
        }
    }
    for (int k = 0; k < 3; ++k) {
        Eigen::Vector3d tp = t, tm = t;
        tp[k] += h;
        tm[k] -= h;
        const std::vector<double> rp = evaluate(q, tp.data(), nullptr, nullptr);
        const std::vector<double> rm = evaluate(q, tm.data(), nullptr, nullptr);
        for (int i = 0; i < n; ++i) EXPECT_NEAR(jt(i, k), (rp[i] - rm[i]) / (2 * h), 1e-6);
    }
}

TEST_F(IcpCostTest, QuaternionJacobianIsTheDerivativeAtTheNormalisedQuaternion) {
    // Evaluate normalises q, so r depends on q / |q| only: its ambient
    // derivative has no component along q, and central differences in the
    // raw four components (not on the manifold) must give the analytic rows.
    const Eigen::Quaterniond q0 = q_true * Eigen::Quaterniond(Eigen::AngleAxisd(
                                               0.3, Eigen::Vector3d(-1, 0.4, 0.8).normalized()));
    const double q[4] = {q0.x(), q0.y(), q0.z(), q0.w()};
    const Eigen::Vector3d t = t_true + Eigen::Vector3d(-0.5, 1.0, 2.0);
    const int n = static_cast<int>(corr.size());
    Eigen::Matrix<double, Eigen::Dynamic, 4, Eigen::RowMajor> jq(n, 4);
    Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor> jt(n, 3);
    evaluate(q, t.data(), jq.data(), jt.data());
    const double h = 1e-6;
    for (int k = 0; k < 4; ++k) {
        double qp[4] = {q[0], q[1], q[2], q[3]}, qm[4] = {q[0], q[1], q[2], q[3]};
        qp[k] += h;
        qm[k] -= h;
        const std::vector<double> rp = evaluate(qp, t.data(), nullptr, nullptr);
        const std::vector<double> rm = evaluate(qm, t.data(), nullptr, nullptr);
        for (int i = 0; i < n; ++i) {
            EXPECT_NEAR(jq(i, k), (rp[i] - rm[i]) / (2 * h), 1e-6) << "row " << i << " q" << k;
        }
    }
    const Eigen::Vector4d along_q(q[0], q[1], q[2], q[3]);
    EXPECT_LT((jq * along_q).cwiseAbs().maxCoeff(), 1e-9);
}

TEST_F(IcpCostTest, RejectedPairsContributeNothing) {
    for (Correspondence& c : corr) c.s = 0.0;
    const double q[4] = {0, 0, 0, 1};
    const Eigen::Vector3d t(5, 5, 5);
    Eigen::Matrix<double, Eigen::Dynamic, 4, Eigen::RowMajor> jq(corr.size(), 4);
    Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor> jt(corr.size(), 3);
    for (double r : evaluate(q, t.data(), jq.data(), jt.data())) EXPECT_EQ(r, 0.0);
    EXPECT_EQ(jq.norm() + jt.norm(), 0.0);
}

}  // namespace
}  // namespace pickcell
