#include "avt/link/security.h"

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <memory>
#include <sstream>
#include <vector>

#include <openssl/bio.h>
#include <openssl/bn.h>
#include <openssl/err.h>
#include <openssl/evp.h>
#include <openssl/pem.h>
#include <openssl/pkcs7.h>
#include <openssl/rand.h>
#include <openssl/x509.h>
#include <openssl/x509v3.h>

#include "avt/base/error.h"
#include "avt/base/input_file.h"

namespace avt::link {

namespace fs = std::filesystem;

namespace {

// OpenSSL's objects, freed on scope exit
struct Free {
  void operator()(BIO* p) const { BIO_free_all(p); }
  void operator()(X509* p) const { X509_free(p); }
  void operator()(EVP_PKEY* p) const { EVP_PKEY_free(p); }
  void operator()(X509_STORE* p) const { X509_STORE_free(p); }
  void operator()(X509_STORE_CTX* p) const { X509_STORE_CTX_free(p); }
  void operator()(PKCS7* p) const { PKCS7_free(p); }
  void operator()(BIGNUM* p) const { BN_free(p); }
  void operator()(X509_EXTENSION* p) const { X509_EXTENSION_free(p); }
};
template <typename T>
using Ptr = std::unique_ptr<T, Free>;

// OpenSSL's reason for the last failure (its error queue, emptied)
std::string OpenSslReason() {
  std::string out;
  unsigned long e;
  while ((e = ERR_get_error()) != 0) {
    char buf[256];
    ERR_error_string_n(e, buf, sizeof buf);
    if (!out.empty()) out += "; ";
    out += buf;
  }
  return out.empty() ? "no reason given" : out;
}

// certificates, keys and signed documents are a few KiB: the cap of any outside input's guard
constexpr InputKind kCredentialInput{"a credential file", uint64_t{1} << 20};

Ptr<BIO> MemoryOf(const std::string& text) {
  return Ptr<BIO>(BIO_new_mem_buf(text.data(), static_cast<int>(text.size())));
}

Ptr<X509> LoadCertificate(const fs::path& file, const char* what) {
  const std::string text = ReadInputFile(file, kCredentialInput, what);
  Ptr<BIO> bio = MemoryOf(text);
  Ptr<X509> x(PEM_read_bio_X509(bio.get(), nullptr, nullptr, nullptr));
  if (!x) throw ConfigError(file.string(), what, "not a PEM certificate: " + OpenSslReason());
  return x;
}

Ptr<EVP_PKEY> LoadKey(const fs::path& file, const char* what) {
  const std::string text = ReadInputFile(file, kCredentialInput, what);
  Ptr<BIO> bio = MemoryOf(text);
  Ptr<EVP_PKEY> k(PEM_read_bio_PrivateKey(bio.get(), nullptr, nullptr, nullptr));
  if (!k) throw ConfigError(file.string(), what, "not an unencrypted PEM private key: " + OpenSslReason());
  return k;
}

std::string NameOf(X509_NAME* name) {
  Ptr<BIO> bio(BIO_new(BIO_s_mem()));
  X509_NAME_print_ex(bio.get(), name, 0, XN_FLAG_RFC2253);
  char* data = nullptr;
  const long n = BIO_get_mem_data(bio.get(), &data);
  return std::string(data, static_cast<size_t>(n));
}

// "CN=a,O=b" and "/O=b/CN=a" as one sorted set of "key=value" (keys upper case)
std::vector<std::string> NameParts(const std::string& s) {
  std::vector<std::string> parts;
  std::string cur;
  const auto flush = [&] {
    const auto b = cur.find_first_not_of(" \t\n");
    const auto e = cur.find_last_not_of(" \t\n");
    if (b != std::string::npos) {
      std::string p = cur.substr(b, e - b + 1);
      const auto eq = p.find('=');
      if (eq != std::string::npos) {
        for (size_t i = 0; i < eq; ++i) p[i] = static_cast<char>(std::toupper(static_cast<unsigned char>(p[i])));
      }
      parts.push_back(p);
    }
    cur.clear();
  };
  for (char c : s) {
    if (c == ',' || c == '/') {
      flush();
    } else {
      cur += c;
    }
  }
  flush();
  std::sort(parts.begin(), parts.end());
  return parts;
}

// "YYYY-MM-DDTHH:MM:SS" (UTC), the permissions' validity format
std::string IsoTime(std::time_t t) {
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%S", &tm);
  return buf;
}

std::time_t ParseIsoTime(const std::string& s, bool* ok) {
  std::tm tm{};
  *ok = std::sscanf(s.c_str(), "%d-%d-%dT%d:%d:%d", &tm.tm_year, &tm.tm_mon, &tm.tm_mday, &tm.tm_hour, &tm.tm_min,
                    &tm.tm_sec) == 6;
  tm.tm_year -= 1900;
  tm.tm_mon -= 1;
  return timegm(&tm);
}

// the text between <tag> and </tag> from `from`; npos: none
std::string Element(const std::string& xml, const std::string& tag, size_t from, size_t* end) {
  const std::string open = "<" + tag + ">", close = "</" + tag + ">";
  const size_t b = xml.find(open, from);
  if (b == std::string::npos) {
    *end = std::string::npos;
    return {};
  }
  const size_t e = xml.find(close, b);
  if (e == std::string::npos) {
    *end = std::string::npos;
    return {};
  }
  *end = e + close.size();
  return xml.substr(b + open.size(), e - b - open.size());
}

// The signed document's content, verified against the CA (throws naming the file)
std::string VerifySigned(const fs::path& file, X509* ca, const char* what) {
  const std::string text = ReadInputFile(file, kCredentialInput, what);
  Ptr<BIO> bio = MemoryOf(text);
  BIO* content = nullptr;
  Ptr<PKCS7> p7(SMIME_read_PKCS7(bio.get(), &content));
  Ptr<BIO> content_owner(content);
  if (!p7) throw ConfigError(file.string(), what, "not an S/MIME signed document: " + OpenSslReason());
  Ptr<X509_STORE> store(X509_STORE_new());
  X509_STORE_add_cert(store.get(), ca);
  Ptr<BIO> out(BIO_new(BIO_s_mem()));
  if (PKCS7_verify(p7.get(), nullptr, store.get(), content, out.get(), PKCS7_TEXT) != 1) {
    throw ConfigError(file.string(), what, "its signature does not verify against the CA (" + NameOf(X509_get_subject_name(ca)) +
                                               "): " + OpenSslReason());
  }
  char* data = nullptr;
  const long n = BIO_get_mem_data(out.get(), &data);
  std::string xml(data, static_cast<size_t>(n));
  return xml;
}

void WriteFile(const fs::path& file, const std::string& text, fs::perms mode) {
  const fs::path tmp = file.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw ConfigError(tmp.string(), "", "cannot write: " + std::error_code(errno, std::generic_category()).message());
    out << text;
    out.close();
    if (!out) throw ConfigError(tmp.string(), "", "write failed");
  }
  fs::permissions(tmp, mode, fs::perm_options::replace);
  fs::rename(tmp, file);
}

std::string PemOf(X509* x) {
  Ptr<BIO> bio(BIO_new(BIO_s_mem()));
  PEM_write_bio_X509(bio.get(), x);
  char* data = nullptr;
  const long n = BIO_get_mem_data(bio.get(), &data);
  return std::string(data, static_cast<size_t>(n));
}

std::string PemOf(EVP_PKEY* k) {
  Ptr<BIO> bio(BIO_new(BIO_s_mem()));
  PEM_write_bio_PrivateKey(bio.get(), k, nullptr, nullptr, 0, nullptr, nullptr);
  char* data = nullptr;
  const long n = BIO_get_mem_data(bio.get(), &data);
  return std::string(data, static_cast<size_t>(n));
}

[[noreturn]] void Fail(const fs::path& where, const std::string& what) {
  throw ConfigError(where.string(), "security", what + ": " + OpenSslReason());
}

Ptr<EVP_PKEY> NewKey(const fs::path& where) {
  // ECDSA on P-256: one of the two key kinds the PKI-DH plugin takes (the other is RSA-2048)
  Ptr<EVP_PKEY> k(EVP_EC_gen("P-256"));
  if (!k) Fail(where, "cannot make a P-256 key");
  return k;
}

void AddExtension(X509* x, X509* issuer, int nid, const char* value, const fs::path& where) {
  X509V3_CTX ctx;
  X509V3_set_ctx(&ctx, issuer ? issuer : x, x, nullptr, nullptr, 0);
  Ptr<X509_EXTENSION> e(X509V3_EXT_conf_nid(nullptr, &ctx, nid, value));
  if (!e || X509_add_ext(x, e.get(), -1) != 1) Fail(where, std::string("cannot add the extension ") + value);
}

// A certificate for `key` named `subject` (pairs of field, value), signed by issuer (null: itself)
Ptr<X509> NewCertificate(EVP_PKEY* key, const std::vector<std::pair<const char*, std::string>>& subject, X509* issuer,
                         EVP_PKEY* issuer_key, int days, bool ca, const fs::path& where) {
  Ptr<X509> x(X509_new());
  X509_set_version(x.get(), 2);
  Ptr<BIGNUM> serial(BN_new());
  BN_rand(serial.get(), 63, BN_RAND_TOP_ANY, BN_RAND_BOTTOM_ANY);
  BN_to_ASN1_INTEGER(serial.get(), X509_get_serialNumber(x.get()));
  X509_gmtime_adj(X509_getm_notBefore(x.get()), -3600);  // an hour back: clocks a little behind still accept it
  X509_gmtime_adj(X509_getm_notAfter(x.get()), static_cast<long>(days) * 86400L);
  X509_set_pubkey(x.get(), key);
  X509_NAME* name = X509_get_subject_name(x.get());
  for (const auto& [field, value] : subject) {
    X509_NAME_add_entry_by_txt(name, field, MBSTRING_UTF8, reinterpret_cast<const unsigned char*>(value.c_str()), -1, -1, 0);
  }
  X509_set_issuer_name(x.get(), issuer ? X509_get_subject_name(issuer) : name);
  AddExtension(x.get(), issuer, NID_basic_constraints, ca ? "critical,CA:TRUE" : "critical,CA:FALSE", where);
  AddExtension(x.get(), issuer, NID_key_usage, ca ? "critical,keyCertSign,cRLSign,digitalSignature" : "critical,digitalSignature",
               where);
  AddExtension(x.get(), issuer, NID_subject_key_identifier, "hash", where);
  if (X509_sign(x.get(), issuer_key, EVP_sha256()) <= 0) Fail(where, "cannot sign the certificate");
  return x;
}

// The document signed by the CA as S/MIME, detached, as text (the XML stays readable in the
// file): what `openssl smime -sign -text` writes, and the access control plugin verifies
std::string SignDocument(const std::string& xml, X509* ca, EVP_PKEY* ca_key, const fs::path& where) {
  Ptr<BIO> in = MemoryOf(xml);
  const int flags = PKCS7_DETACHED | PKCS7_TEXT;
  Ptr<PKCS7> p7(PKCS7_sign(ca, ca_key, nullptr, in.get(), flags));
  if (!p7) Fail(where, "cannot sign the document");
  Ptr<BIO> again = MemoryOf(xml);
  Ptr<BIO> out(BIO_new(BIO_s_mem()));
  if (SMIME_write_PKCS7(out.get(), p7.get(), again.get(), flags) != 1) Fail(where, "cannot write the signed document");
  char* data = nullptr;
  const long n = BIO_get_mem_data(out.get(), &data);
  return std::string(data, static_cast<size_t>(n));
}

const char* const kStateTopics[] = {"cell_status", "joint_states", "wrench", "tool_pose", "workpiece_pose", "cloud"};
const char* const kCommandTopic = "operator_command";

std::string Domains(const CredentialOptions& o) {
  return "<domains><id_range><min>" + std::to_string(o.domain_min) + "</min><max>" + std::to_string(o.domain_max) +
         "</max></id_range></domains>";
}

std::string GovernanceXml(const CredentialOptions& o) {
  // Our choices (docs/DEPLOYMENT.md): nobody unauthenticated joins; discovery and liveliness are
  // encrypted (a stranger on the network learns no topic); every topic of the namespace read- and
  // write-controlled, its submessages and payloads encrypted. RTPS-level protection is off: the
  // submessage protection already covers what an attacker could forge, at one cipher per sample.
  return "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
         "<dds xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\" "
         "xsi:noNamespaceSchemaLocation=\"http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_governance.xsd\">\n"
         "  <domain_access_rules>\n    <domain_rule>\n      " + Domains(o) + "\n"
         "      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>\n"
         "      <enable_join_access_control>true</enable_join_access_control>\n"
         "      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>\n"
         "      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>\n"
         "      <rtps_protection_kind>NONE</rtps_protection_kind>\n"
         "      <topic_access_rules>\n        <topic_rule>\n"
         "          <topic_expression>*</topic_expression>\n"
         "          <enable_discovery_protection>true</enable_discovery_protection>\n"
         "          <enable_liveliness_protection>true</enable_liveliness_protection>\n"
         "          <enable_read_access_control>true</enable_read_access_control>\n"
         "          <enable_write_access_control>true</enable_write_access_control>\n"
         "          <metadata_protection_kind>ENCRYPT</metadata_protection_kind>\n"
         "          <data_protection_kind>ENCRYPT</data_protection_kind>\n"
         "        </topic_rule>\n      </topic_access_rules>\n    </domain_rule>\n  </domain_access_rules>\n</dds>\n";
}

std::string PermissionsXml(const std::string& subject, SecurityRole role, const CredentialOptions& o) {
  const auto topics = [&](bool state) {
    std::string t;
    const auto add = [&](const char* name) { t += "<topic>rt/" + o.name_space + "/" + name + "</topic>"; };
    if (state) {
      for (const char* s : kStateTopics) add(s);
    } else {
      add(kCommandTopic);
    }
    return "<topics>" + t + "</topics>";
  };
  std::string rule;
  switch (role) {
    case SecurityRole::kCell:
      rule = "<publish>" + topics(true) + "</publish><subscribe>" + topics(false) + "</subscribe>";
      break;
    case SecurityRole::kStation:
      rule = "<publish>" + topics(false) + "</publish><subscribe>" + topics(true) + "</subscribe>";
      break;
    case SecurityRole::kViewer:
      rule = "<subscribe>" + topics(true) + "</subscribe>";
      break;
  }
  const std::time_t now = std::time(nullptr);
  return "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
         "<dds xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\" "
         "xsi:noNamespaceSchemaLocation=\"http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_permissions.xsd\">\n"
         "  <permissions>\n    <grant name=\"" + subject + "\">\n"
         "      <subject_name>" + subject + "</subject_name>\n"
         "      <validity><not_before>" + IsoTime(now - 3600) + "</not_before><not_after>" +
         IsoTime(now + static_cast<std::time_t>(o.days) * 86400) + "</not_after></validity>\n"
         "      <allow_rule>\n        " + Domains(o) + "\n        " + rule + "\n      </allow_rule>\n"
         "      <default>DENY</default>\n    </grant>\n  </permissions>\n</dds>\n";
}

bool PlainSiteName(const std::string& s) {
  if (s.empty() || s.size() > 48) return false;
  for (char c : s) {
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-')) return false;
  }
  return true;
}

}  // namespace

SecurityFiles CredentialsIn(const fs::path& dir, const std::string& site) {
  SecurityFiles f;
  f.ca = dir / "ca.pem";
  f.governance = dir / "governance.p7s";
  f.certificate = dir / site / "identity.pem";
  f.private_key = dir / site / "identity.key";
  f.permissions = dir / site / "permissions.p7s";
  return f;
}

std::string CertificateSubject(const fs::path& certificate) {
  Ptr<X509> x = LoadCertificate(certificate, "certificate");
  return NameOf(X509_get_subject_name(x.get()));
}

void CheckCredentials(const SecurityFiles& f, const std::string& source) {
  const std::string in = source.empty() ? "" : " (the credentials of " + source + ")";
  Ptr<X509> ca = LoadCertificate(f.ca, "identity CA");
  Ptr<X509> cert = LoadCertificate(f.certificate, "identity certificate");
  Ptr<EVP_PKEY> key = LoadKey(f.private_key, "private key");
  const std::string subject = NameOf(X509_get_subject_name(cert.get()));
  // the certificate: issued by the CA, valid now
  {
    Ptr<X509_STORE> store(X509_STORE_new());
    X509_STORE_add_cert(store.get(), ca.get());
    Ptr<X509_STORE_CTX> ctx(X509_STORE_CTX_new());
    X509_STORE_CTX_init(ctx.get(), store.get(), cert.get(), nullptr);
    if (X509_verify_cert(ctx.get()) != 1) {
      const int e = X509_STORE_CTX_get_error(ctx.get());
      throw ConfigError(f.certificate.string(), "identity certificate",
                        subject + ": " + X509_verify_cert_error_string(e) + " (checked against the CA " + f.ca.string() +
                            ", " + NameOf(X509_get_subject_name(ca.get())) + ")" + in);
    }
  }
  if (X509_check_private_key(cert.get(), key.get()) != 1) {
    ERR_clear_error();
    throw ConfigError(f.private_key.string(), "private key",
                      "is not the key of the certificate " + f.certificate.string() + " (" + subject + ")" + in);
  }
  // the documents: signed by the CA (the permissions CA is the identity CA)
  const std::string governance = VerifySigned(f.governance, ca.get(), "governance");
  if (governance.find("<domain_access_rules>") == std::string::npos) {
    throw ConfigError(f.governance.string(), "governance", "has no <domain_access_rules>: not a DDS Security governance document");
  }
  const std::string permissions = VerifySigned(f.permissions, ca.get(), "permissions");
  // a grant for this certificate's subject, valid now
  const auto want = NameParts(subject);
  size_t at = 0;
  bool found = false;
  while (true) {
    size_t end = 0;
    const std::string grant = Element(permissions, "subject_name", at, &end);
    if (end == std::string::npos) break;
    at = end;
    if (NameParts(grant) != want) continue;
    found = true;
    size_t e1 = 0, e2 = 0;
    const std::string before = Element(permissions, "not_before", at, &e1);
    const std::string after = Element(permissions, "not_after", at, &e2);
    bool ok1 = false, ok2 = false;
    const std::time_t b = ParseIsoTime(before, &ok1), a = ParseIsoTime(after, &ok2);
    const std::time_t now = std::time(nullptr);
    if (!ok1 || !ok2) {
      throw ConfigError(f.permissions.string(), "permissions", "the grant for " + subject + " has no readable <validity>" + in);
    }
    if (now < b) {
      throw ConfigError(f.permissions.string(), "permissions", "the grant for " + subject + " is valid only from " + before + " UTC" + in);
    }
    if (now > a) {
      throw ConfigError(f.permissions.string(), "permissions",
                        "the grant for " + subject + " expired at " + after + " UTC: issue new credentials "
                        "(avteleop security issue)" + in);
    }
    break;
  }
  if (!found) {
    throw ConfigError(f.permissions.string(), "permissions",
                      "has no grant for the certificate's subject " + subject + " (" + f.certificate.string() + ")" + in);
  }
}

void InitCredentials(const fs::path& dir, const CredentialOptions& o, bool replace) {
  if (fs::exists(dir / "ca.pem") && !replace) {
    throw ConfigError((dir / "ca.pem").string(), "security",
                      "a CA is already there: `avteleop security issue` renews a site's credentials from it; "
                      "--replace makes a new CA (every site then needs the new files)");
  }
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw ConfigError(dir.string(), "security", "cannot make the directory: " + ec.message());
  const Ptr<EVP_PKEY> ca_key = NewKey(dir);
  const std::time_t now = std::time(nullptr);
  // the CA's name carries when it was made and a random tag: two CAs are told apart in messages
  // (and by OpenSSL, which looks an issuer up by its name)
  unsigned char tag[4];
  if (RAND_bytes(tag, sizeof tag) != 1) Fail(dir, "no random bytes");
  char tag_hex[9];
  std::snprintf(tag_hex, sizeof tag_hex, "%02x%02x%02x%02x", tag[0], tag[1], tag[2], tag[3]);
  const Ptr<X509> ca = NewCertificate(ca_key.get(),
                                      {{"O", "avteleop"}, {"CN", "avteleop CA " + IsoTime(now) + "Z " + tag_hex}}, nullptr,
                                      ca_key.get(), o.ca_days, true, dir);
  WriteFile(dir / "ca.key", PemOf(ca_key.get()), fs::perms::owner_read | fs::perms::owner_write);
  WriteFile(dir / "ca.pem", PemOf(ca.get()), fs::perms::owner_read | fs::perms::owner_write | fs::perms::group_read |
                                                 fs::perms::others_read);
  const std::string governance = GovernanceXml(o);
  WriteFile(dir / "governance.xml", governance, fs::perms::owner_read | fs::perms::owner_write | fs::perms::group_read |
                                                    fs::perms::others_read);
  WriteFile(dir / "governance.p7s", SignDocument(governance, ca.get(), ca_key.get(), dir),
            fs::perms::owner_read | fs::perms::owner_write | fs::perms::group_read | fs::perms::others_read);
  IssueCredentials(dir, "cell", SecurityRole::kCell, o);
  IssueCredentials(dir, "station", SecurityRole::kStation, o);
}

void IssueCredentials(const fs::path& dir, const std::string& site, SecurityRole role, const CredentialOptions& o) {
  if (!PlainSiteName(site)) {
    throw ConfigError(dir.string(), "security", "a site's name is letters, digits, _ and - (at most 48): '" + site + "'");
  }
  const Ptr<X509> ca = LoadCertificate(dir / "ca.pem", "identity CA");
  const Ptr<EVP_PKEY> ca_key = LoadKey(dir / "ca.key", "CA key");
  if (X509_check_private_key(ca.get(), ca_key.get()) != 1) {
    ERR_clear_error();
    throw ConfigError((dir / "ca.key").string(), "CA key", "is not the key of " + (dir / "ca.pem").string());
  }
  const fs::path site_dir = dir / site;
  std::error_code ec;
  fs::create_directories(site_dir, ec);
  if (ec) throw ConfigError(site_dir.string(), "security", "cannot make the directory: " + ec.message());
  const Ptr<EVP_PKEY> key = NewKey(site_dir);
  const Ptr<X509> cert = NewCertificate(key.get(), {{"O", "avteleop"}, {"CN", site}}, ca.get(), ca_key.get(), o.days, false,
                                        site_dir);
  const std::string subject = NameOf(X509_get_subject_name(cert.get()));
  const std::string permissions = PermissionsXml(subject, role, o);
  const auto readable = fs::perms::owner_read | fs::perms::owner_write | fs::perms::group_read | fs::perms::others_read;
  // the key first, then what names it: a site never finds a certificate without its key
  WriteFile(site_dir / "identity.key", PemOf(key.get()), fs::perms::owner_read | fs::perms::owner_write);
  WriteFile(site_dir / "identity.pem", PemOf(cert.get()), readable);
  WriteFile(site_dir / "permissions.xml", permissions, readable);
  WriteFile(site_dir / "permissions.p7s", SignDocument(permissions, ca.get(), ca_key.get(), site_dir), readable);
}

}  // namespace avt::link
