// gtest main for camera tests: runs the whole test process in a network namespace of its
// own that holds only `lo`, entered before any thread starts. Every test can then serve
// and open 127.0.0.1:3956, ctest -j is safe, and no packet (discovery included) leaves the
// namespace (docs gige.md). Needs root or user namespaces; fails loudly otherwise.
#include <gtest/gtest.h>
#include <net/if.h>
#include <sched.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

namespace {

bool enterLoopbackOnlyNamespace() {
    if (unshare(CLONE_NEWNET) != 0) {
        std::fprintf(stderr, "netns_main: unshare(CLONE_NEWNET) failed: %s (run as root)\n",
                     std::strerror(errno));
        return false;
    }
    const int fd = socket(AF_INET, SOCK_DGRAM, 0);
    ifreq ifr{};
    std::strncpy(ifr.ifr_name, "lo", IFNAMSIZ - 1);
    const bool ok = fd >= 0 && ioctl(fd, SIOCGIFFLAGS, &ifr) == 0 &&
                    (ifr.ifr_flags |= IFF_UP | IFF_RUNNING, ioctl(fd, SIOCSIFFLAGS, &ifr) == 0);
    if (!ok) std::fprintf(stderr, "netns_main: cannot bring lo up: %s\n", std::strerror(errno));
    if (fd >= 0) close(fd);
    return ok;
}

}  // namespace

int main(int argc, char** argv) {
    if (!enterLoopbackOnlyNamespace()) return 1;
    testing::InitGoogleTest(&argc, argv);
    return RUN_ALL_TESTS();
}
