// The server side of HTTP digest authentication (RFC 2617: MD5, qop="auth") as an IRC5's RWS 1.0
// asks for it, and the session cookies it hands out afterwards. One implementation for the
// controller emulator and the bridge's test fakes (test/support/fake_rws_server.hpp); the client
// side is libcurl's (rws_client.cpp). No HTTP library here: header values in, header values out.
#pragma once

#include <map>
#include <string>

namespace laam {
namespace emu {

/// The realm an IRC5 names in its digest challenge.
constexpr const char* kRwsRealm = "validusers@robapi.abb";

/// Lower-case hexadecimal MD5 of `text`.
std::string md5Hex(const std::string& text);

/// The `name=value` / `name="value"` pairs of a digest header, without the leading "Digest ".
std::map<std::string, std::string> parseDigestFields(const std::string& fields);

/// The value of cookie `name` in a Cookie header; "" if it is not there.
std::string cookieValue(const std::string& cookies, const std::string& name);

/// The WWW-Authenticate value of a 401: realm kRwsRealm, qop "auth", MD5, this nonce and opaque.
std::string digestChallenge(const std::string& nonce, const std::string& opaque);

/// What checkDigest found in an Authorization header.
struct DigestCheck {
  bool valid = false;  ///< "Digest", user and realm match and the response fits the password
  std::string nonce;   ///< the nonce the client answered (the caller checks that it issued it)
  std::string uri;     ///< the uri the client hashed (the caller may check it against the target)
};

/// Checks an Authorization header of a `method` request against `user` / `password` (realm
/// kRwsRealm, with or without qop). Whether the nonce is one the server issued is the caller's
/// check: DigestCheck::nonce.
DigestCheck checkDigest(const std::string& authorization, const std::string& method, const std::string& user,
                        const std::string& password);

}  // namespace emu
}  // namespace laam
