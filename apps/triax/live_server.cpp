#include "live_server.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <fmt/format.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace triax::cli {
namespace {

constexpr std::size_t kLongestRequest = 8192;
constexpr std::size_t kBacklogLimit = 4 << 20;  // a client this far behind is dropped

void set_nonblocking(int fd) { ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) | O_NONBLOCK); }

std::string response(const char* status, const char* type, const std::string& body) {
  return fmt::format(
      "HTTP/1.1 {}\r\nContent-Type: {}\r\nContent-Length: {}\r\nCache-Control: no-store\r\nConnection: close\r\n\r\n{}",
      status, type, body.size(), body);
}

}  // namespace

Expected<std::unique_ptr<LiveServer>> LiveServer::start(int port, std::string page) {
  if (port < 0 || port > 65535) return Error{fmt::format("--serve {}: expected a port, 0..65535", port)};
  const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return Error{fmt::format("--serve: cannot open a socket: {}", std::strerror(errno))};
  const int one = 1;
  ::setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_port = htons(static_cast<std::uint16_t>(port));
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::bind(fd, reinterpret_cast<sockaddr*>(&address), sizeof address) != 0 || ::listen(fd, 16) != 0) {
    const int e = errno;
    ::close(fd);
    return Error{fmt::format("--serve {}: cannot listen on 127.0.0.1:{}: {}", port, port, std::strerror(e))};
  }
  socklen_t length = sizeof address;
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&address), &length);
  set_nonblocking(fd);
  std::unique_ptr<LiveServer> server(new LiveServer(fd, ntohs(address.sin_port), std::move(page)));
  if (::pipe2(server->wake_, O_CLOEXEC | O_NONBLOCK) != 0) {
    return Error{fmt::format("--serve: cannot make a pipe: {}", std::strerror(errno))};
  }
  server->thread_ = std::thread([s = server.get()] { s->serve(); });
  return server;
}

LiveServer::LiveServer(int listener, int port, std::string page)
    : listener_(listener), port_(port), page_(std::move(page)) {}

LiveServer::~LiveServer() {
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
  }
  if (wake_[1] >= 0) (void)!::write(wake_[1], "x", 1);
  if (thread_.joinable()) thread_.join();
  for (Client& c : clients_) ::close(c.fd);
  ::close(listener_);
  for (int fd : wake_) {
    if (fd >= 0) ::close(fd);
  }
}

void LiveServer::publish(std::string json) {
  {
    std::lock_guard lock(mutex_);
    latest_ = std::move(json);
    ++version_;
  }
  (void)!::write(wake_[1], "x", 1);  // a full pipe already wakes it
}

void LiveServer::respond(Client& c) {
  const std::size_t end = c.request.find("\r\n");
  const std::string first = c.request.substr(0, end);
  const std::size_t space = first.find(' ');
  const std::string method = first.substr(0, space);
  std::string path = space == std::string::npos ? "" : first.substr(space + 1, first.find(' ', space + 1) - space - 1);
  path = path.substr(0, path.find('?'));
  c.close_after = true;
  if (method != "GET") {
    c.out = response("405 Method Not Allowed", "text/plain", "triax live serves GET only\n");
  } else if (path == "/" || path == "/index.html") {
    c.out = response("200 OK", "text/html; charset=utf-8", page_);
  } else if (path == "/events") {
    c.events = true;
    c.close_after = false;
    c.out =
        "HTTP/1.1 200 OK\r\nContent-Type: text/event-stream\r\nCache-Control: no-store\r\nConnection: "
        "keep-alive\r\n\r\n"
        "retry: 1000\n\n";
  } else {
    c.out = response("404 Not Found", "text/plain", "triax live serves / and /events\n");
  }
}

bool LiveServer::send_some(Client& c) {
  while (!c.out.empty()) {
    const ssize_t n = ::send(c.fd, c.out.data(), c.out.size(), MSG_NOSIGNAL);
    if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) return true;
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    c.out.erase(0, static_cast<std::size_t>(n));
  }
  return true;
}

void LiveServer::serve() {
  std::vector<pollfd> polled;
  while (true) {
    std::string latest;
    std::uint64_t version = 0;
    {
      std::lock_guard lock(mutex_);
      if (stop_) return;
      latest = latest_;
      version = version_;
    }
    // Each client of /events gets the latest update it lacks.
    for (Client& c : clients_) {
      if (c.events && c.sent < version && !latest.empty()) {
        c.out += "data: " + latest + "\n\n";
        c.sent = version;
      }
    }
    polled.clear();
    polled.push_back({listener_, POLLIN, 0});
    polled.push_back({wake_[0], POLLIN, 0});
    for (const Client& c : clients_) {
      polled.push_back({c.fd, static_cast<short>(POLLIN | (c.out.empty() ? 0 : POLLOUT)), 0});
    }
    if (::poll(polled.data(), polled.size(), 1000) < 0 && errno != EINTR) return;
    if (polled[1].revents & POLLIN) {
      char drain[256];
      while (::read(wake_[0], drain, sizeof drain) > 0) {
      }
    }
    std::vector<Client> kept;
    for (std::size_t k = 0; k < clients_.size(); ++k) {
      Client& c = clients_[k];
      const short events = polled[k + 2].revents;
      bool alive = true;
      if (events & (POLLIN | POLLHUP | POLLERR)) {
        char buffer[4096];
        const ssize_t n = ::recv(c.fd, buffer, sizeof buffer, 0);
        if (n == 0 || (n < 0 && errno != EAGAIN && errno != EINTR)) {
          alive = false;  // the browser went away
        } else if (n > 0 && !c.events && c.out.empty()) {
          c.request.append(buffer, static_cast<std::size_t>(n));
          if (c.request.find("\r\n\r\n") != std::string::npos) {
            respond(c);
          } else if (c.request.size() > kLongestRequest) {
            c.out = response("431 Request Header Fields Too Large", "text/plain", "request too long\n");
            c.close_after = true;
          }
        }
      }
      if (alive && !c.out.empty() && !send_some(c)) alive = false;
      if (alive && c.close_after && c.out.empty()) alive = false;
      if (alive && c.out.size() > kBacklogLimit) alive = false;
      if (alive) {
        kept.push_back(std::move(c));
      } else {
        ::close(c.fd);
      }
    }
    clients_ = std::move(kept);
    if (polled[0].revents & POLLIN) {
      while (true) {
        const int fd = ::accept4(listener_, nullptr, nullptr, SOCK_CLOEXEC | SOCK_NONBLOCK);
        if (fd < 0) break;
        clients_.push_back({fd, {}, {}});
      }
    }
  }
}

}  // namespace triax::cli
