add_library(pickcell_matching
    align.cpp cluster_view.cpp cover_check.cpp disparity.cpp gates.cpp icp.cpp icp_cost.cpp
    match.cpp piece_contacts.cpp pose.cpp ranking.cpp)
target_link_libraries(pickcell_matching
    PUBLIC pickcell_templates pickcell_core Ceres::ceres Eigen3::Eigen ${OpenCV_LIBS}
    PRIVATE TBB::tbb)
