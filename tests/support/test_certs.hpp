// Certificates for a test, made with the `openssl` command-line tool (Debian `openssl`).
//
// A TestCa is a self-signed CA (P-256 key, valid 2 days) in a folder of its own; issue()
// signs a certificate for a server (SAN IP:127.0.0.1 and DNS:localhost unless `names`
// says otherwise, extendedKeyUsage serverAuth) or a client (clientAuth) with it. Every
// file is PEM, keys unencrypted. Throws std::runtime_error naming the failed command (its
// output is in <dir>/openssl.log).
#pragma once

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

namespace aura::test {

struct CertFiles {
  std::filesystem::path cert_file;
  std::filesystem::path key_file;
};

class TestCa {
 public:
  // Makes <dir>/<name>-ca.pem and its key.
  TestCa(std::filesystem::path dir, std::string name) : dir_(std::move(dir)), name_(std::move(name)) {
    std::filesystem::create_directories(dir_);
    run("openssl req -x509 -new -newkey ec -pkeyopt ec_paramgen_curve:prime256v1 -nodes -days 2 -subj '/CN=" + name_ +
        " test CA' -addext basicConstraints=critical,CA:TRUE -addext keyUsage=critical,keyCertSign,cRLSign -keyout '" +
        key().string() + "' -out '" + ca_file().string() + "'");
  }

  const std::filesystem::path& dir() const { return dir_; }
  std::filesystem::path ca_file() const { return dir_ / (name_ + "-ca.pem"); }

  // A certificate `cn` signed by this CA: <dir>/<cn>.pem and <cn>.key. `names`: the
  // subjectAltName ("IP:127.0.0.1,DNS:localhost" for a server when empty; none for a client).
  CertFiles issue(const std::string& cn, bool server, const std::string& names = "") const {
    const CertFiles out{dir_ / (cn + ".pem"), dir_ / (cn + ".key")};
    const auto csr = dir_ / (cn + ".csr"), ext = dir_ / (cn + ".ext");
    std::ofstream(ext) << "basicConstraints=CA:FALSE\n"
                       << "extendedKeyUsage=" << (server ? "serverAuth" : "clientAuth") << "\n"
                       << (server || !names.empty() ? "subjectAltName=" + (names.empty() ? "IP:127.0.0.1,DNS:localhost"
                                                                                          : names) + "\n"
                                                    : "");
    run("openssl req -new -newkey ec -pkeyopt ec_paramgen_curve:prime256v1 -nodes -subj '/CN=" + cn + "' -keyout '" +
        out.key_file.string() + "' -out '" + csr.string() + "'");
    run("openssl x509 -req -days 2 -in '" + csr.string() + "' -CA '" + ca_file().string() + "' -CAkey '" +
        key().string() + "' -CAcreateserial -CAserial '" + (dir_ / (name_ + "-ca.srl")).string() + "' -extfile '" +
        ext.string() + "' -out '" + out.cert_file.string() + "'");
    return out;
  }

 private:
  std::filesystem::path key() const { return dir_ / (name_ + "-ca.key"); }

  void run(const std::string& command) const {
    const std::string logged = command + " >>'" + (dir_ / "openssl.log").string() + "' 2>&1";
    if (std::system(logged.c_str()) != 0)
      throw std::runtime_error("failed: " + command + " (see " + (dir_ / "openssl.log").string() + ")");
  }

  std::filesystem::path dir_;
  std::string name_;
};

}  // namespace aura::test
