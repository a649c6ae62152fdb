// The tests' Beast client (see beast_client.hpp).
#include "beast_client.hpp"

// Boost 1.74's asio/awaitable.hpp uses std::exchange without including <utility> (C++20).
#include <utility>

#include <boost/asio/connect.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>

namespace teleop::test {

namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
namespace net = boost::asio;
using tcp = net::ip::tcp;

HttpReply http_get(std::uint16_t port, const std::string& target) {
  net::io_context ioc;
  tcp::socket s(ioc);
  s.connect(tcp::endpoint(net::ip::make_address("127.0.0.1"), port));
  http::request<http::empty_body> req{http::verb::get, target, 11};
  req.set(http::field::host, "127.0.0.1");
  req.keep_alive(false);
  http::write(s, req);
  beast::flat_buffer buf;
  http::response_parser<http::string_body> parser;
  parser.body_limit(16u << 20);
  http::read(s, buf, parser);
  const auto& res = parser.get();
  HttpReply r;
  r.status = static_cast<int>(res.result_int());
  r.content_type = std::string(res[http::field::content_type]);
  r.body = res.body();
  beast::error_code ec;
  s.shutdown(tcp::socket::shutdown_both, ec);
  return r;
}

struct WsClient::Impl {
  net::io_context ioc;
  websocket::stream<tcp::socket> ws{ioc};
};

WsClient::WsClient(std::uint16_t port, const std::string& target, const std::string& subprotocol)
    : impl_(std::make_unique<Impl>()) {
  impl_->ws.next_layer().connect(tcp::endpoint(net::ip::make_address("127.0.0.1"), port));
  if (!subprotocol.empty()) {
    impl_->ws.set_option(websocket::stream_base::decorator(
        [subprotocol](websocket::request_type& r) { r.set(http::field::sec_websocket_protocol, subprotocol); }));
  }
  websocket::response_type res;
  impl_->ws.handshake(res, "127.0.0.1", target);
  chosen_ = std::string(res[http::field::sec_websocket_protocol]);
}

WsClient::~WsClient() {
  beast::error_code ec;
  impl_->ws.close(websocket::close_code::normal, ec);
}

WsMessage WsClient::read() {
  beast::flat_buffer buf;
  impl_->ws.read(buf);
  return {impl_->ws.got_binary(), beast::buffers_to_string(buf.data())};
}

void WsClient::send_text(const std::string& text) {
  impl_->ws.text(true);
  impl_->ws.write(net::buffer(text));
}

void WsClient::send_binary(const std::string& bytes) {
  impl_->ws.binary(true);
  impl_->ws.write(net::buffer(bytes));
}

}  // namespace teleop::test
