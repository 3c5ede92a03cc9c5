#pragma once
// The viewer's web server (websocketpp over standalone asio, Debian's libwebsocketpp-dev):
// one port on 127.0.0.1 serves the page's files over HTTP and the state over a
// WebSocket (/ws). Frames are pushed to every open connection; a connection that has
// more than a bound of unsent bytes gets no new frame until it drains (a slow browser
// loses frames, it never makes the viewer wait). Messages from the page (recording
// controls) go to a callback on the server's thread.
#include <atomic>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <thread>

namespace aar::viewer {

class Server {
 public:
  /// Serves the files of `web_dir` (index.html, viewer.js, ...). `port` 0: a free one.
  /// Binds `address` only (127.0.0.1 unless asked). Throws std::runtime_error naming the
  /// address and port when it cannot listen.
  Server(std::filesystem::path web_dir, const std::string& address, uint16_t port);
  ~Server();
  uint16_t port() const { return port_; }
  /// Sends `frame` to every connection that keeps up; thread-safe. Returns the
  /// connections it went to.
  int broadcast(const std::string& frame);
  /// Messages from the page (called on the server's thread).
  void on_message(std::function<void(const std::string&)> f);
  /// Connections open now; frames dropped for slow connections so far.
  int connections() const { return connections_; }
  uint64_t dropped() const { return dropped_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  uint16_t port_ = 0;
  std::atomic<int> connections_{0};
  std::atomic<uint64_t> dropped_{0};
};

}  // namespace aar::viewer
