// The link's DDS Security credentials (core/link/security.h): what `avteleop security init` makes
// passes the checks, each way of breaking it is refused naming the file and the check, and a
// secured cell and a secured station (another process) exchange the seam's messages.
// Loopback only; every wait is bounded.
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

#include <doctest/doctest.h>

#include "avt/base/error.h"
#include "avt/link/dds_link.h"
#include "avt/link/security.h"
#include "test_support.h"

extern char** environ;

using namespace avt;
namespace fs = std::filesystem;

namespace {

// The refusal's message (file, field, reason) of a check that must fail
std::string Refusal(const link::SecurityFiles& f) {
  try {
    link::CheckCredentials(f, "cell.toml");
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "(accepted)";
}

const fs::path& Credentials() {
  static const fs::path dir = [] {
    const fs::path d = test::ScratchDir("link_security_unit");
    link::InitCredentials(d / "ours", {});
    link::InitCredentials(d / "other", {});
    return d;
  }();
  return dir;
}

}  // namespace

TEST_CASE("security: the credentials init makes pass the checks; another init refuses to replace the CA") {
  const fs::path ours = Credentials() / "ours";
  for (const char* site : {"cell", "station"}) {
    CHECK_NOTHROW(link::CheckCredentials(link::CredentialsIn(ours, site), "cell.toml"));
    CHECK(link::CertificateSubject(ours / site / "identity.pem") == std::string("CN=") + site + ",O=avteleop");
  }
  CHECK((fs::status(ours / "ca.key").permissions() & fs::perms::group_read) == fs::perms::none);
  CHECK((fs::status(ours / "cell/identity.key").permissions() & fs::perms::others_read) == fs::perms::none);
  CHECK_THROWS_WITH_AS(link::InitCredentials(ours, {}), doctest::Contains("a CA is already there"), ConfigError);
  // two CAs are two names (OpenSSL finds an issuer by its name)
  CHECK(link::CertificateSubject(ours / "ca.pem") != link::CertificateSubject(Credentials() / "other/ca.pem"));
  // the permissions say who may publish what
  std::ifstream in(ours / "station/permissions.xml");
  std::stringstream s;
  s << in.rdbuf();
  const std::string station = s.str();
  CHECK(station.find("<publish><topics><topic>rt/avteleop/operator_command</topic></topics></publish>") != std::string::npos);
  CHECK(station.find("<default>DENY</default>") != std::string::npos);
}

TEST_CASE("security: each broken credential is refused naming the file and the check") {
  const fs::path ours = Credentials() / "ours", other = Credentials() / "other";
  link::SecurityFiles f = link::CredentialsIn(ours, "cell");
  f.private_key = ours / "station/identity.key";  // another site's key
  CHECK(Refusal(f).find("station/identity.key: private key: is not the key of the certificate") != std::string::npos);
  f = link::CredentialsIn(ours, "cell");
  f.ca = other / "ca.pem";  // the certificate of another CA
  CHECK(Refusal(f).find("cell/identity.pem: identity certificate: CN=cell,O=avteleop: unable to get local issuer "
                        "certificate") != std::string::npos);
  f = link::CredentialsIn(ours, "cell");
  f.governance = other / "governance.p7s";  // a document another CA signed
  CHECK(Refusal(f).find("other/governance.p7s: governance: its signature does not verify against the CA") != std::string::npos);
  f = link::CredentialsIn(ours, "cell");
  f.permissions = ours / "station/permissions.p7s";  // a grant for another subject
  CHECK(Refusal(f).find("has no grant for the certificate's subject CN=cell,O=avteleop") != std::string::npos);
  f = link::CredentialsIn(ours, "nobody");  // not there
  CHECK(Refusal(f).find("nobody/identity.pem: identity certificate: a credential file that does not exist") !=
        std::string::npos);
  f = link::CredentialsIn(ours, "cell");
  f.private_key = "/dev/zero";  // outside input's guard: no reader sees a device
  CHECK(Refusal(f).find("/dev/zero: private key: expected a credential file, found a character device") != std::string::npos);
  // expired: a site issued for -1 days
  const fs::path expired = Credentials() / "expired";
  fs::remove_all(expired);
  fs::copy(ours, expired, fs::copy_options::recursive);
  link::CredentialOptions o;
  o.days = -1;
  link::IssueCredentials(expired, "cell", link::SecurityRole::kCell, o);
  CHECK(Refusal(link::CredentialsIn(expired, "cell")).find("identity certificate: CN=cell,O=avteleop: certificate has expired") !=
        std::string::npos);
  // a re-issue (a rotation) is accepted and is a new key
  const fs::path rotated = Credentials() / "rotated";
  fs::remove_all(rotated);
  fs::copy(ours, rotated, fs::copy_options::recursive);
  link::IssueCredentials(rotated, "cell", link::SecurityRole::kCell, {});
  CHECK_NOTHROW(link::CheckCredentials(link::CredentialsIn(rotated, "cell"), ""));
  std::ifstream a(ours / "cell/identity.pem"), b(rotated / "cell/identity.pem");
  std::stringstream sa, sb;
  sa << a.rdbuf();
  sb << b.rdbuf();
  CHECK(sa.str() != sb.str());
  CHECK_THROWS_WITH_AS(link::IssueCredentials(ours, "../escape", link::SecurityRole::kViewer, {}),
                       doctest::Contains("a site's name is letters, digits"), ConfigError);
}

TEST_CASE("security: a secured cell and a secured station in another process cross both ways") {
  // One identity per process and domain: Cyclone DDS 0.10 checks a second participant's topics
  // against the first's permissions (a cell and a station in one process on one domain are
  // refused: "Not Allowed By Security"); the two sites are two programs anyway.
  const fs::path ours = Credentials() / "ours";
  const int domain = 120 + static_cast<int>(getpid() % 100);
  link::DdsLinkOptions o;
  o.domain = domain;
  o.interface = "lo";
  o.source = "test.toml";
  o.joint_names = {"a1", "a2", "a3", "a4", "a5", "a6"};
  o.security = link::CredentialsIn(ours, "cell");
  link::DdsLink cell(link::Role::kCell, o);
  CHECK(cell.secured());
  const std::string program = (test::BinaryDir() / "bin/test_link_peer").string();
  std::string domain_arg = std::to_string(domain), credentials = ours.string();
  char* argv[] = {const_cast<char*>(program.c_str()), domain_arg.data(), credentials.data(), nullptr};
  pid_t child = 0;
  REQUIRE(posix_spawn(&child, program.c_str(), nullptr, nullptr, argv, environ) == 0);
  const auto t0 = std::chrono::steady_clock::now();
  const auto since = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
  // the station echoes the d we send: a round trip through two processes, authenticated and encrypted
  cell::CellFeedback f;
  f.tool.valid = true;
  cell::OperatorCommand got;
  bool echoed = false;
  for (uint64_t k = 1; since() < 7.0 && !echoed; ++k) {
    f.sequence = k;
    f.d = 0.5;
    f.stamp_s = f.tool.stamp_s = since();
    cell.SendFeedback(since(), f);
    if (cell.ReceiveCommand(since(), &got) && got.stylus.z() == 0.5) echoed = true;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  MESSAGE("secured: the station's echo after " << since() << " s (the handshake included)");
  CHECK(echoed);
  CHECK(cell.stats().refused == 0);
  for (uint64_t k = 1000000; since() < 9.0; ++k) {  // let it go
    f.sequence = k;
    f.d = 123.0;
    cell.SendFeedback(since(), f);
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
    int status = 0;
    if (waitpid(child, &status, WNOHANG) == child) {
      child = 0;
      CHECK(WIFEXITED(status));
      CHECK(WEXITSTATUS(status) == 0);
      break;
    }
  }
  if (child) {
    kill(child, SIGKILL);
    waitpid(child, nullptr, 0);
    FAIL("the station process did not finish");
  }
}
