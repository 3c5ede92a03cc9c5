#include "server.h"

#define ASIO_STANDALONE
#include <websocketpp/config/asio_no_tls.hpp>
#include <websocketpp/server.hpp>

#include <fstream>
#include <mutex>
#include <set>
#include <sstream>
#include <stdexcept>

namespace aar::viewer {

namespace {
using WsServer = websocketpp::server<websocketpp::config::asio>;
using Hdl = websocketpp::connection_hdl;
constexpr size_t kMaxBuffered = 512 * 1024;  // unsent bytes per connection before frames are dropped

std::string content_type(const std::filesystem::path& p) {
  const auto e = p.extension().string();
  if (e == ".html") return "text/html; charset=utf-8";
  if (e == ".js") return "text/javascript; charset=utf-8";
  if (e == ".css") return "text/css; charset=utf-8";
  if (e == ".json") return "application/json";
  if (e == ".png") return "image/png";
  return "application/octet-stream";
}
}  // namespace

struct Server::Impl {
  WsServer ws;
  std::filesystem::path web_dir;
  std::mutex mu;
  std::set<Hdl, std::owner_less<Hdl>> conns;
  std::function<void(const std::string&)> on_message;
  std::thread thread;
};

Server::Server(std::filesystem::path web_dir, const std::string& address, uint16_t port)
    : impl_(std::make_unique<Impl>()) {
  auto& s = impl_->ws;
  impl_->web_dir = std::move(web_dir);
  s.clear_access_channels(websocketpp::log::alevel::all);
  s.clear_error_channels(websocketpp::log::elevel::all);
  s.init_asio();
  s.set_reuse_addr(true);
  s.set_open_handler([this](Hdl h) {
    std::lock_guard<std::mutex> l(impl_->mu);
    impl_->conns.insert(h);
    connections_ = static_cast<int>(impl_->conns.size());
  });
  auto gone = [this](Hdl h) {
    std::lock_guard<std::mutex> l(impl_->mu);
    impl_->conns.erase(h);
    connections_ = static_cast<int>(impl_->conns.size());
  };
  s.set_close_handler(gone);
  s.set_fail_handler(gone);
  s.set_message_handler([this](Hdl, WsServer::message_ptr m) {
    std::function<void(const std::string&)> f;
    {
      std::lock_guard<std::mutex> l(impl_->mu);
      f = impl_->on_message;
    }
    if (f) f(m->get_payload());
  });
  s.set_http_handler([this](Hdl h) {
    auto con = impl_->ws.get_con_from_hdl(h);
    std::string res = con->get_resource();
    res = res.substr(0, res.find('?'));
    if (res == "/") res = "/index.html";
    // Only plain file names of the page's folder (no "..", no sub-folders).
    const std::string name = res.substr(1);
    if (name.empty() || name.find('/') != std::string::npos || name.find("..") != std::string::npos) {
      con->set_status(websocketpp::http::status_code::not_found);
      con->set_body("not found\n");
      return;
    }
    std::ifstream f(impl_->web_dir / name, std::ios::binary);
    if (!f) {
      con->set_status(websocketpp::http::status_code::not_found);
      con->set_body("not found: " + name + "\n");
      return;
    }
    std::ostringstream ss;
    ss << f.rdbuf();
    con->set_status(websocketpp::http::status_code::ok);
    con->append_header("Content-Type", content_type(name));
    con->append_header("Cache-Control", "no-store");
    con->set_body(ss.str());
  });
  asio::error_code ec;
  asio::ip::tcp::endpoint ep(asio::ip::make_address(address, ec), port);
  if (ec) throw std::runtime_error("viewer: '" + address + "' is not an IP address");
  s.listen(ep, ec);
  if (ec)
    throw std::runtime_error("viewer: cannot listen on " + address + ":" + std::to_string(port) + ": " + ec.message() +
                             (port ? " (choose another view.port, or 0 for a free one)" : ""));
  s.start_accept(ec);
  if (ec) throw std::runtime_error("viewer: cannot accept on " + address + ": " + ec.message());
  asio::error_code ec2;
  port_ = s.get_local_endpoint(ec2).port();
  impl_->thread = std::thread([this] {
    try {
      impl_->ws.run();
    } catch (const std::exception&) {
    }
  });
}

Server::~Server() {
  asio::error_code ec;
  impl_->ws.stop_listening(ec);
  {
    std::lock_guard<std::mutex> l(impl_->mu);
    for (auto& h : impl_->conns) impl_->ws.close(h, websocketpp::close::status::going_away, "viewer stopped", ec);
  }
  impl_->ws.stop();
  if (impl_->thread.joinable()) impl_->thread.join();
}

void Server::on_message(std::function<void(const std::string&)> f) {
  std::lock_guard<std::mutex> l(impl_->mu);
  impl_->on_message = std::move(f);
}

int Server::broadcast(const std::string& frame) {
  std::vector<Hdl> to;
  {
    std::lock_guard<std::mutex> l(impl_->mu);
    to.assign(impl_->conns.begin(), impl_->conns.end());
  }
  int n = 0;
  for (auto& h : to) {
    websocketpp::lib::error_code ec;
    auto con = impl_->ws.get_con_from_hdl(h, ec);
    if (ec || !con) continue;
    if (con->get_buffered_amount() > kMaxBuffered) {
      ++dropped_;
      continue;
    }
    // send() only queues (asio writes it on the server's thread).
    impl_->ws.send(h, frame, websocketpp::frame::opcode::text, ec);
    if (!ec) ++n;
  }
  return n;
}

}  // namespace aar::viewer
