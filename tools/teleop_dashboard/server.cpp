// teleop_dashboard's server (see server.hpp). Everything runs on one io_context thread: the
// capture queue is drained on a timer, so sessions, the live view and the sockets need no locks.
#include "server.hpp"

#include "foxglove.hpp"
#include "teleop/runtime/shutdown.hpp"
#include "teleop/transport/topics.hpp"
#include "teleop_dashboard_web.hpp"

// Boost 1.74's asio/awaitable.hpp uses std::exchange without including <utility> (C++20).
#include <utility>

#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>

#include <charconv>
#include <chrono>
#include <cstdio>
#include <deque>
#include <fstream>
#include <functional>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string_view>
#include <vector>

namespace teleop::dashboard {

namespace {

namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
namespace net = boost::asio;
using tcp = net::ip::tcp;
using Frame = std::shared_ptr<const std::string>;

class WsSession;

// The sessions and what they are fed from; owned by run_server, outlives every session's use.
struct Hub {
  const ServerOptions& options;
  LiveCapture& capture;
  LiveView& view;
  CommandLink* commands;  // --allow-input
  std::string session_id;
  std::vector<std::weak_ptr<WsSession>> sessions;
  std::uint64_t dropped_frames{0};  // not sent to a slow client
  std::uint64_t reported_drops{0};
  std::chrono::steady_clock::time_point last_drop_warning{};
  // One client drives the leader at a time: the first whose advertise was taken, until it
  // unadvertises or goes (then the leader hears nothing: its silence timeout holds it).
  std::weak_ptr<WsSession> controller;
  std::uint32_t next_client_id{1};

  void forward(const Sample& s);
  void push_live();
  [[nodiscard]] bool claim(const std::shared_ptr<WsSession>& s, std::uint32_t client_id);
  void release(const WsSession* s, std::uint32_t client_id);
  [[nodiscard]] bool controls(const WsSession* s) const {
    return !controller.expired() && controller.lock().get() == s;
  }
};

class WsSession : public std::enable_shared_from_this<WsSession> {
 public:
  enum class Kind { foxglove, live };
  WsSession(tcp::socket&& socket, Kind kind, Hub& hub)
      : ws_(std::move(socket)),
        kind_(kind),
        hub_(hub),
        publish_(hub.commands != nullptr),
        client_id_(hub.next_client_id++) {}

  void run(http::request<http::string_body> req) {
    req_ = std::move(req);
    ws_.set_option(websocket::stream_base::timeout::suggested(beast::role_type::server));
    const bool fox = kind_ == Kind::foxglove;
    ws_.set_option(websocket::stream_base::decorator([fox](websocket::response_type& res) {
      res.set(http::field::server, "teleop_dashboard");
      if (fox) res.set(http::field::sec_websocket_protocol, foxglove::kSubprotocol);
    }));
    ws_.async_accept(req_, [self = shared_from_this()](beast::error_code ec) { self->on_accept(ec); });
  }

  // Queues a frame; a client that falls behind loses frames (counted) instead of growing memory.
  void send(Frame f, bool binary) {
    if (closed_) return;
    if (queue_.size() >= hub_.options.max_queued_frames) {
      ++hub_.dropped_frames;
      return;
    }
    queue_.emplace_back(std::move(f), binary);
    if (queue_.size() == 1) write_next();
  }

  [[nodiscard]] Kind kind() const noexcept { return kind_; }
  [[nodiscard]] bool idle() const noexcept { return queue_.empty(); }
  foxglove::Subscriptions subscriptions;
  std::int64_t live_cursor{0};

 private:
  void on_accept(beast::error_code ec) {
    if (ec) return;
    hub_.sessions.push_back(weak_from_this());
    if (kind_ == Kind::foxglove) {
      send(std::make_shared<const std::string>(foxglove::server_info(hub_.session_id, hub_.commands != nullptr)),
           false);
      send(std::make_shared<const std::string>(foxglove::advertise(hub_.capture.channels())), false);
    } else {
      live_cursor = 0;               // a new page gets the whole history first
      if (hub_.commands != nullptr)  // the page then offers control, over the Foxglove protocol
        reply(R"({"op":"input","allowed":true,"topic":")" + std::string(transport::topics::kOperatorCommand) + "\"}");
      send(std::make_shared<const std::string>(hub_.view.json_since(live_cursor)), false);
      live_cursor = hub_.view.last_index();
    }
    do_read();
  }

  void do_read() {
    ws_.async_read(rbuf_, [self = shared_from_this()](beast::error_code ec, std::size_t) { self->on_read(ec); });
  }

  void on_read(beast::error_code ec) {
    if (ec) {
      closed_ = true;
      hub_.release(this, client_id_);
      return;
    }
    if (kind_ == Kind::foxglove) {
      if (ws_.got_text()) {
        on_text(beast::buffers_to_string(rbuf_.data()));
      } else {
        on_binary(beast::buffers_to_string(rbuf_.data()));
      }
    }
    rbuf_.consume(rbuf_.size());
    do_read();
  }

  void reply(std::string text) { send(std::make_shared<const std::string>(std::move(text)), false); }

  void on_text(const std::string& text) {
    auto answer = foxglove::apply_client_message(text, subscriptions, hub_.capture.channels().size(), publish_);
    if (answer) reply(std::move(*answer));
    if (!publish_.advertised()) {
      hub_.release(this, client_id_);
    } else if (!hub_.claim(shared_from_this(), client_id_)) {
      publish_.drop();
      reply(foxglove::status(1, "advertise refused: another client has control of the leader (one at a time)"));
    }
  }

  void on_binary(const std::string& frame) {
    auto decoded = publish_.message(frame);
    if (decoded.status) reply(std::move(*decoded.status));
    if (decoded.input && hub_.controls(this)) (void)hub_.commands->publish(client_id_, *decoded.input);
  }

  void write_next() {
    ws_.binary(queue_.front().second);
    ws_.async_write(net::buffer(*queue_.front().first),
                    [self = shared_from_this()](beast::error_code ec, std::size_t) { self->on_write(ec); });
  }

  void on_write(beast::error_code ec) {
    if (ec) {
      closed_ = true;
      queue_.clear();
      return;
    }
    queue_.pop_front();
    if (!queue_.empty()) write_next();
  }

  websocket::stream<beast::tcp_stream> ws_;
  Kind kind_;
  Hub& hub_;
  http::request<http::string_body> req_;
  beast::flat_buffer rbuf_;
  std::deque<std::pair<Frame, bool>> queue_;
  bool closed_{false};
  foxglove::ClientPublish publish_;
  std::uint32_t client_id_;
};

bool Hub::claim(const std::shared_ptr<WsSession>& s, std::uint32_t client_id) {
  const auto holder = controller.lock();
  if (holder && holder != s) return false;
  if (!holder) std::fprintf(stderr, "teleop_dashboard: input: client %u has control of the leader\n", client_id);
  controller = s;
  return true;
}

void Hub::release(const WsSession* s, std::uint32_t client_id) {
  if (!controls(s)) return;
  controller.reset();
  std::fprintf(stderr, "teleop_dashboard: input: client %u released control (%llu commands sent in all)\n", client_id,
               static_cast<unsigned long long>(commands != nullptr ? commands->published() : 0));
}

void Hub::forward(const Sample& s) {
  const std::uint32_t channel_id = capture.channels()[s.channel]->id;
  for (auto& w : sessions) {
    auto ses = w.lock();
    if (!ses || ses->kind() != WsSession::Kind::foxglove) continue;
    for (const auto& [sub, ch] : ses->subscriptions)
      if (ch == channel_id)
        ses->send(std::make_shared<const std::string>(
                      foxglove::message_data(sub, static_cast<std::uint64_t>(s.log_ns), s.cdr())),
                  true);
  }
}

void Hub::push_live() {
  std::erase_if(sessions, [](const std::weak_ptr<WsSession>& w) { return w.expired(); });
  for (auto& w : sessions) {
    auto ses = w.lock();
    // A page still receiving the previous push gets the frames it missed with the next one.
    if (!ses || ses->kind() != WsSession::Kind::live || !ses->idle()) continue;
    ses->send(std::make_shared<const std::string>(view.json_since(ses->live_cursor)), false);
    ses->live_cursor = view.last_index();
  }
}

struct Reply {
  http::status status{http::status::ok};
  std::string type{"text/plain; charset=utf-8"};
  std::string body;
};

bool read_file(const std::string& path, std::string& out) {
  std::ifstream f(path, std::ios::binary);
  if (!f) return false;
  std::ostringstream s;
  s << f.rdbuf();
  out = s.str();
  return true;
}

Reply route(const Hub& hub, std::string_view target) {
  const auto q = target.find('?');
  const std::string_view path = target.substr(0, q);
  const std::string_view query = q == std::string_view::npos ? std::string_view{} : target.substr(q + 1);
  if (path == "/" || path == "/index.html") return {http::status::ok, "text/html; charset=utf-8", web::kIndexHtml};
  if (path == "/dashboard.js") return {http::status::ok, "text/javascript; charset=utf-8", web::kDashboardJs};
  if (path == "/input.js") return {http::status::ok, "text/javascript; charset=utf-8", web::kInputJs};
  if (path == "/api/frames") {
    std::int64_t since = 0;
    if (query.starts_with("since=")) {
      const std::string_view v = query.substr(6);
      (void)std::from_chars(v.data(), v.data() + v.size(), since);
    }
    return {http::status::ok, "application/json", hub.view.json_since(since)};
  }
  if (path == "/api/channels")
    return {http::status::ok, "application/json", foxglove::advertise(hub.capture.channels())};
  // Debian's libjs-chart.js, read from the system path at run time (no copy, no CDN).
  constexpr std::string_view kJs = "/js/";
  if (path.starts_with(kJs)) {
    const std::string_view name = path.substr(kJs.size());
    if (name.empty() || name.find('/') != std::string_view::npos || name.find("..") != std::string_view::npos)
      return {http::status::not_found, "text/plain; charset=utf-8", "not found\n"};
    const std::string file = hub.options.js_dir + "/" + std::string(name);
    Reply r{http::status::ok, "text/javascript; charset=utf-8", {}};
    if (!read_file(file, r.body))
      return {http::status::not_found, "text/plain; charset=utf-8",
              file + " is not there: install Debian's libjs-chart.js or give --js-dir\n"};
    return r;
  }
  return {http::status::not_found, "text/plain; charset=utf-8", "not found\n"};
}

class HttpSession : public std::enable_shared_from_this<HttpSession> {
 public:
  HttpSession(tcp::socket&& socket, Hub& hub) : stream_(std::move(socket)), hub_(hub) {}
  void run() { do_read(); }

 private:
  void do_read() {
    req_ = {};
    stream_.expires_after(std::chrono::seconds(60));
    http::async_read(stream_, buffer_, req_,
                     [self = shared_from_this()](beast::error_code ec, std::size_t) { self->on_read(ec); });
  }

  void on_read(beast::error_code ec) {
    if (ec) {
      if (ec == http::error::end_of_stream) stream_.socket().shutdown(tcp::socket::shutdown_send, ec);
      return;
    }
    if (websocket::is_upgrade(req_)) {
      const std::string_view protocols = req_[http::field::sec_websocket_protocol];
      const bool fox = protocols.find(foxglove::kSubprotocol) != std::string_view::npos;
      if (fox || req_.target() == "/live") {
        stream_.expires_never();
        std::make_shared<WsSession>(stream_.release_socket(), fox ? WsSession::Kind::foxglove : WsSession::Kind::live,
                                    hub_)
            ->run(std::move(req_));
        return;
      }
      return respond({http::status::bad_request, "text/plain; charset=utf-8",
                      "WebSocket: ask for subprotocol foxglove.websocket.v1, or open /live\n"});
    }
    if (req_.method() != http::verb::get && req_.method() != http::verb::head)
      return respond({http::status::method_not_allowed, "text/plain; charset=utf-8", "GET only\n"});
    respond(route(hub_, req_.target()));
  }

  void respond(Reply r) {
    auto res = std::make_shared<http::response<http::string_body>>(r.status, req_.version());
    res->set(http::field::server, "teleop_dashboard");
    res->set(http::field::content_type, r.type);
    res->set(http::field::cache_control, "no-store");
    res->keep_alive(req_.keep_alive());
    const bool head = req_.method() == http::verb::head;
    res->body() = std::move(r.body);
    res->prepare_payload();
    if (head) res->body().clear();
    http::async_write(stream_, *res, [self = shared_from_this(), res](beast::error_code ec, std::size_t) {
      if (ec) return;
      if (res->need_eof()) {
        self->stream_.socket().shutdown(tcp::socket::shutdown_send, ec);
        return;
      }
      self->do_read();
    });
  }

  beast::tcp_stream stream_;
  Hub& hub_;
  beast::flat_buffer buffer_;
  http::request<http::string_body> req_;
};

class Listener : public std::enable_shared_from_this<Listener> {
 public:
  Listener(net::io_context& ioc, const tcp::endpoint& ep, Hub& hub) : acceptor_(ioc), hub_(hub) {
    acceptor_.open(ep.protocol());
    acceptor_.set_option(net::socket_base::reuse_address(true));
    acceptor_.bind(ep);
    acceptor_.listen(net::socket_base::max_listen_connections);
  }
  [[nodiscard]] std::uint16_t port() const { return acceptor_.local_endpoint().port(); }
  void accept() {
    acceptor_.async_accept([self = shared_from_this()](beast::error_code ec, tcp::socket s) {
      if (!ec) std::make_shared<HttpSession>(std::move(s), self->hub_)->run();
      if (self->acceptor_.is_open()) self->accept();
    });
  }

 private:
  tcp::acceptor acceptor_;
  Hub& hub_;
};

// Drops are never silent: on stderr as they grow, at most once a second.
void report_drops(const LiveCapture& capture, Hub& hub, std::chrono::steady_clock::time_point now) {
  std::uint64_t drops = hub.dropped_frames;
  for (const auto& ch : capture.channels()) drops += ch->dropped.load(std::memory_order_relaxed);
  if (drops <= hub.reported_drops || now - hub.last_drop_warning < std::chrono::seconds(1)) return;
  hub.last_drop_warning = now;
  hub.reported_drops = drops;
  std::uint64_t queue = 0;
  for (const auto& ch : capture.channels()) queue += ch->dropped.load(std::memory_order_relaxed);
  std::fprintf(stderr,
               "teleop_dashboard: WARNING %llu samples dropped so far (receive queue full: %llu, slow WebSocket "
               "clients: %llu)\n",
               static_cast<unsigned long long>(drops), static_cast<unsigned long long>(queue),
               static_cast<unsigned long long>(hub.dropped_frames));
}

}  // namespace

std::optional<bool> is_loopback(const std::string& bind) {
  beast::error_code ec;
  const auto a = net::ip::make_address(bind, ec);
  if (ec) return std::nullopt;
  if (a.is_v6() && a.to_v6().is_v4_mapped())
    return net::ip::make_address_v4(net::ip::v4_mapped, a.to_v6()).is_loopback();
  return a.is_loopback();
}

void run_server(const ServerOptions& o, LiveCapture& capture, LiveView& view, CommandLink* commands) {
  Hub hub{o, capture, view, commands, std::to_string(realtime_ns()), {}, 0, 0, {}, {}, 1};
  net::io_context ioc{1};
  beast::error_code ec;
  const auto address = net::ip::make_address(o.bind, ec);
  if (ec) throw std::runtime_error("--bind " + o.bind + ": not an IP address");
  std::shared_ptr<Listener> listener;
  try {
    listener = std::make_shared<Listener>(ioc, tcp::endpoint{address, o.port}, hub);
  } catch (const boost::system::system_error& e) {
    throw std::runtime_error("cannot listen on " + o.bind + ":" + std::to_string(o.port) + ": " + e.code().message());
  }
  listener->accept();
  capture.subscribe();
  const std::string host = address.is_v6() ? "[" + o.bind + "]" : o.bind;
  std::fprintf(stderr, "teleop_dashboard: serving on http://%s:%u/ (Foxglove WebSocket: ws://%s:%u/)\n", host.c_str(),
               listener->port(), host.c_str(), listener->port());

  using clock = std::chrono::steady_clock;
  const auto t0 = clock::now();
  const auto frame_period =
      std::chrono::duration_cast<clock::duration>(std::chrono::duration<double>(1.0 / o.frame_rate_hz));
  auto next_frame = t0 + frame_period;
  net::steady_timer tick(ioc);
  std::function<void()> on_tick = [&] {
    capture.drain([&](const Sample& s) {
      view.on_sample(s);
      hub.forward(s);
    });
    const auto now = clock::now();
    if (now >= next_frame) {
      next_frame += frame_period;
      if (next_frame < now) next_frame = now + frame_period;  // after a stall, do not catch up in a burst
      view.make_frame(realtime_ns());
      hub.push_live();
      capture.report_matches();
      report_drops(capture, hub, now);
    }
    if (runtime::shutdown_requested() ||
        (o.duration_s > 0 && now - t0 >= std::chrono::duration<double>(o.duration_s))) {
      ioc.stop();
      return;
    }
    tick.expires_after(std::chrono::milliseconds(5));
    tick.async_wait([&](beast::error_code e) {
      if (!e) on_tick();
    });
  };
  on_tick();
  ioc.run();
}

}  // namespace teleop::dashboard
