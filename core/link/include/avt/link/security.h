// DDS Security for the link (docs/DEPLOYMENT.md, "Securing the link"): the credentials of the
// OMG DDS Security specification's builtin plugins, which Debian's Cyclone DDS ships —
// authentication "PKI-DH" (X.509 identities, Diffie-Hellman key agreement), access control
// "Permissions" (signed governance and permissions documents) and cryptography "AES-GCM-GMAC".
//
// One CA per cell signs everything: the sites' identity certificates, the governance document
// (what is protected: every avteleop topic, discovery and liveliness encrypted, no unauthenticated
// participant) and each site's permissions document (what it may publish and subscribe to: only
// the station may publish the operator's command; only the cell its state).
//
// The layout `avteleop security init DIR` makes (and `[link] security = "DIR"` reads):
//   DIR/ca.pem                 the CA's certificate (both sites; the identity CA and the permissions CA)
//   DIR/ca.key                 the CA's private key: keep it off the sites (it issues identities)
//   DIR/governance.p7s         the governance document, signed by the CA (S/MIME), both sites
//   DIR/SITE/identity.pem      the site's certificate (CN=SITE, O=avteleop), signed by the CA
//   DIR/SITE/identity.key      its private key (mode 0600; only that site)
//   DIR/SITE/permissions.p7s   its permissions, signed by the CA
//   DIR/SITE/permissions.xml, DIR/governance.xml   the same documents unsigned, to read
// SITE is "cell", "station", or a name `avteleop security issue` was given (a viewer).
//
// None of this runs on a real-time path.
#pragma once

#include <filesystem>
#include <string>

namespace avt::link {

// The files of one participant's credentials.
struct SecurityFiles {
  std::filesystem::path ca;           // identity CA and permissions CA (one CA per cell)
  std::filesystem::path certificate;  // the participant's identity certificate (PEM)
  std::filesystem::path private_key;  // its private key (PEM, unencrypted: the site starts unattended)
  std::filesystem::path governance;   // signed governance document (S/MIME)
  std::filesystem::path permissions;  // signed permissions document (S/MIME)
};

// What a site may do on the link.
enum class SecurityRole {
  kCell,     // publishes the state topics, subscribes to the operator's command
  kStation,  // publishes the operator's command, subscribes to the state topics
  kViewer,   // subscribes to the state topics, publishes nothing (a monitor, a ROS 2 tool)
};

// The credentials of `site` in DIR (the layout above).
SecurityFiles CredentialsIn(const std::filesystem::path& dir, const std::string& site);

// Checks, before DDS does, what DDS will check — so that a refusal says which file and which
// check: every file there and readable; the certificates and the key parse; the certificate
// issued by the CA, valid now, its key the private key's; the governance and permissions signed
// by the CA; a grant in the permissions for the certificate's subject, valid now. Throws
// avt::ConfigError(file, check, reason) — `source` (the cell file) is named in the reason.
void CheckCredentials(const SecurityFiles& files, const std::string& source);

// The subject of a certificate as "CN=station,O=avteleop" (for messages); throws ConfigError.
std::string CertificateSubject(const std::filesystem::path& certificate);

struct CredentialOptions {
  int days = 365;            // the sites' certificates and permissions are valid this long from now
  int ca_days = 3650;        // the CA's certificate
  std::string name_space = "avteleop";  // the topics "rt/<name_space>/..." the documents name
  // the DDS domains the documents cover: Cyclone DDS's access control reads ids up to 230 only
  int domain_min = 0, domain_max = 230;
};

// Makes a new CA in DIR, the governance document, and the cell's and the station's credentials.
// Refuses (ConfigError) when DIR already holds a CA, unless `replace` (a new CA: every site must
// then get the new files — how a compromised key is revoked).
void InitCredentials(const std::filesystem::path& dir, const CredentialOptions& options, bool replace = false);

// Issues a site's credentials from DIR's CA: a new key, certificate and permissions (for `role`).
// Issuing an existing site again is the rotation of its key (the old certificate stays valid
// until it expires: see docs/DEPLOYMENT.md). Files are written beside and renamed into place.
void IssueCredentials(const std::filesystem::path& dir, const std::string& site, SecurityRole role,
                      const CredentialOptions& options);

}  // namespace avt::link
