// `triax live --serve PORT`: one page on localhost, its updates pushed as server-sent
// events. A thread serves GET / (the page) and GET /events (the stream: each update one
// "data: JSON" event, the latest sent at once to a client that joins; a slow client gets
// the latest only, never a backlog); anything else is 404. Only 127.0.0.1 is listened on.
#pragma once

#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "triax/core/expected.hpp"

namespace triax::cli {

class LiveServer {
 public:
  // `port` 0: one the system picks (see port()).
  static Expected<std::unique_ptr<LiveServer>> start(int port, std::string page);
  ~LiveServer();
  LiveServer(const LiveServer&) = delete;
  LiveServer& operator=(const LiveServer&) = delete;

  int port() const { return port_; }
  // The next update (thread-safe): sent to every client of /events.
  void publish(std::string json);

 private:
  struct Client {
    int fd;
    std::string request;  // until its blank line
    std::string out;      // bytes still to send
    bool events = false;  // a client of /events
    bool close_after = false;
    std::uint64_t sent = 0;  // the update it has
  };
  LiveServer(int listener, int port, std::string page);
  void serve();
  void respond(Client& c);
  bool send_some(Client& c);  // false: the client is gone (what it could take is sent)

  int listener_;
  int port_;
  std::string page_;
  int wake_[2] = {-1, -1};
  std::mutex mutex_;
  std::string latest_;
  std::uint64_t version_ = 0;
  bool stop_ = false;
  std::vector<Client> clients_;  // the serving thread's only
  std::thread thread_;
};

}  // namespace triax::cli
