// ReservePort: a TCP port on 127.0.0.1 that stays reserved for this test process, for a server
// whose address must be known before it starts: one started later than its client (an outage),
// one restarted on the same address, a child process given --listen=127.0.0.1:PORT, or an
// address where nothing must answer.
//
// Why not "bind, read the port, close": between the close and the server's bind another process
// (a test ctest runs in parallel) may take the port. Here the socket stays bound, never
// listening, with SO_REUSEADDR and SO_REUSEPORT: connections to the port are refused until a
// server listens on it, the kernel hands the port to no one else, and a server of the same user
// that sets SO_REUSEADDR (gRPC, cpp-httplib and the farm's own servers do) can still bind it,
// as often as it restarts. A server that can bind port 0 itself and report it should do that.
#ifndef UAVFARM_TESTS_COMMON_RESERVED_PORT_H_
#define UAVFARM_TESTS_COMMON_RESERVED_PORT_H_

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>

namespace uavfarm {

// Aborts (with the reason) if no port can be reserved: every use needs one.
inline int ReservePort() {
  const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  const int yes = 1;
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  addr.sin_port = 0;
  socklen_t len = sizeof addr;
  if (fd < 0 || ::setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes) != 0 ||
      ::setsockopt(fd, SOL_SOCKET, SO_REUSEPORT, &yes, sizeof yes) != 0 ||
      ::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0 ||
      ::getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len) != 0) {
    std::perror("ReservePort: reserving a port on 127.0.0.1");
    std::abort();
  }
  // The descriptor is kept open on purpose until the process exits: that is the reservation.
  return ntohs(addr.sin_port);
}

}  // namespace uavfarm

#endif  // UAVFARM_TESTS_COMMON_RESERVED_PORT_H_
