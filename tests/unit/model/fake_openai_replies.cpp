// The fake server's reply scripts and its test-side helpers: a closed port, a self-signed
// TLS identity (tests/unit/model/fake_openai_server.hpp).
#include "fake_openai_server.hpp"
#include "model_test_support.hpp"

#include <stdexcept>
#include <string>
#include <utility>

#include <boost/asio.hpp>
#include <openssl/evp.h>
#include <openssl/pem.h>
#include <openssl/x509v3.h>

namespace aura::test {

namespace asio = boost::asio;
using tcp = asio::ip::tcp;

Reply Reply::stream_split(std::size_t piece_bytes, std::chrono::milliseconds pause) {
  Reply reply;
  reply.kind = Kind::stream_split;
  reply.count = piece_bytes;
  reply.delay = pause;
  return reply;
}
Reply Reply::stream_cut(std::size_t deltas_before_cut) {
  Reply reply;
  reply.kind = Kind::stream_cut;
  reply.count = deltas_before_cut;
  return reply;
}
Reply Reply::stream_without_done() {
  Reply reply;
  reply.kind = Kind::stream_without_done;
  return reply;
}

Reply Reply::http_status(int status, std::string body, std::optional<std::string> retry_after) {
  Reply reply;
  reply.kind = Kind::status;
  reply.status = status;
  reply.body = std::move(body);
  reply.retry_after = std::move(retry_after);
  return reply;
}
Reply Reply::malformed_json() {
  Reply reply;
  reply.kind = Kind::malformed_json;
  return reply;
}
Reply Reply::missing_choices() {
  Reply reply;
  reply.kind = Kind::missing_choices;
  return reply;
}
Reply Reply::slow(std::chrono::milliseconds delay) {
  Reply reply;
  reply.kind = Kind::slow;
  reply.delay = delay;
  return reply;
}
Reply Reply::disconnect() {
  Reply reply;
  reply.kind = Kind::disconnect;
  return reply;
}
Reply Reply::hang_up() {
  Reply reply;
  reply.kind = Kind::hang_up;
  return reply;
}
Reply Reply::echo_authorization() {
  Reply reply;
  reply.kind = Kind::echo_authorization;
  reply.status = 401;
  return reply;
}

}  // namespace aura::test

namespace aura::test {

unsigned short closed_port() {
  asio::io_context io;
  tcp::acceptor acceptor(io, tcp::endpoint(asio::ip::make_address("127.0.0.1"), 0));
  const unsigned short port = acceptor.local_endpoint().port();
  acceptor.close();
  return port;
}

}  // namespace aura::test

namespace aura::test {

TlsIdentity make_self_signed_identity() {
  EVP_PKEY* key = EVP_EC_gen("P-256");
  X509* certificate = X509_new();
  if (!key || !certificate) throw std::runtime_error("OpenSSL could not create a key or certificate");
  X509_set_version(certificate, 2);
  ASN1_INTEGER_set(X509_get_serialNumber(certificate), 1);
  X509_gmtime_adj(X509_getm_notBefore(certificate), -3600);
  X509_gmtime_adj(X509_getm_notAfter(certificate), 24 * 3600);
  X509_set_pubkey(certificate, key);
  X509_NAME* name = X509_get_subject_name(certificate);
  X509_NAME_add_entry_by_txt(name, "CN", MBSTRING_ASC, reinterpret_cast<const unsigned char*>("127.0.0.1"), -1, -1, 0);
  X509_set_issuer_name(certificate, name);
  X509V3_CTX context;
  X509V3_set_ctx_nodb(&context);
  X509V3_set_ctx(&context, certificate, certificate, nullptr, nullptr, 0);
  for (const auto& [nid, value] : {std::pair{NID_subject_alt_name, "IP:127.0.0.1"}, std::pair{NID_basic_constraints, "critical,CA:TRUE"}}) {
    X509_EXTENSION* extension = X509V3_EXT_conf_nid(nullptr, &context, nid, value);
    X509_add_ext(certificate, extension, -1);
    X509_EXTENSION_free(extension);
  }
  X509_sign(certificate, key, EVP_sha256());
  const auto to_pem = [](auto write) {
    BIO* bio = BIO_new(BIO_s_mem());
    write(bio);
    char* data = nullptr;
    const long length = BIO_get_mem_data(bio, &data);
    std::string text(data, static_cast<std::size_t>(length));
    BIO_free(bio);
    return text;
  };
  TlsIdentity identity;
  identity.certificate_pem = to_pem([&](BIO* bio) { PEM_write_bio_X509(bio, certificate); });
  identity.private_key_pem = to_pem([&](BIO* bio) { PEM_write_bio_PrivateKey(bio, key, nullptr, nullptr, 0, nullptr, nullptr); });
  X509_free(certificate);
  EVP_PKEY_free(key);
  return identity;
}

}  // namespace aura::test
