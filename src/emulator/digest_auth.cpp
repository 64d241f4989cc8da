// Server-side HTTP digest authentication; see include/laam_correction/emulator/digest_auth.hpp.
#include "laam_correction/emulator/digest_auth.hpp"

#include <openssl/evp.h>

#include <regex>

namespace laam {
namespace emu {

std::string md5Hex(const std::string& text) {
  unsigned char digest[EVP_MAX_MD_SIZE];
  unsigned int length = 0;
  EVP_Digest(text.data(), text.size(), digest, &length, EVP_md5(), nullptr);
  static const char* hex = "0123456789abcdef";
  std::string out;
  for (unsigned int i = 0; i < length; ++i) {
    out += hex[digest[i] >> 4];
    out += hex[digest[i] & 15];
  }
  return out;
}

std::map<std::string, std::string> parseDigestFields(const std::string& fields) {
  std::map<std::string, std::string> out;
  static const std::regex re(R"re((\w+)=(?:"([^"]*)"|([^,\s]*)))re");
  for (auto it = std::sregex_iterator(fields.begin(), fields.end(), re); it != std::sregex_iterator(); ++it)
    out[(*it)[1].str()] = (*it)[2].matched ? (*it)[2].str() : (*it)[3].str();
  return out;
}

std::string cookieValue(const std::string& cookies, const std::string& name) {
  std::size_t pos = 0;
  while (pos < cookies.size()) {
    std::size_t end = cookies.find(';', pos);
    if (end == std::string::npos) end = cookies.size();
    std::string kv = cookies.substr(pos, end - pos);
    const auto first = kv.find_first_not_of(' ');
    kv = first == std::string::npos ? "" : kv.substr(first);
    const auto eq = kv.find('=');
    if (eq != std::string::npos && kv.substr(0, eq) == name) return kv.substr(eq + 1);
    pos = end + 1;
  }
  return "";
}

std::string digestChallenge(const std::string& nonce, const std::string& opaque) {
  return std::string("Digest realm=\"") + kRwsRealm + "\", qop=\"auth\", nonce=\"" + nonce + "\", opaque=\"" + opaque +
         "\", algorithm=\"MD5\", stale=\"FALSE\"";
}

DigestCheck checkDigest(const std::string& authorization, const std::string& method, const std::string& user,
                        const std::string& password) {
  DigestCheck check;
  if (authorization.rfind("Digest ", 0) != 0) return check;
  auto f = parseDigestFields(authorization.substr(7));
  check.nonce = f["nonce"];
  check.uri = f["uri"];
  if (f["username"] != user || f["realm"] != kRwsRealm) return check;
  const std::string ha1 = md5Hex(user + ":" + kRwsRealm + ":" + password);
  const std::string ha2 = md5Hex(method + ":" + f["uri"]);
  const std::string expect =
      f["qop"].empty()
          ? md5Hex(ha1 + ":" + f["nonce"] + ":" + ha2)
          : md5Hex(ha1 + ":" + f["nonce"] + ":" + f["nc"] + ":" + f["cnonce"] + ":" + f["qop"] + ":" + ha2);
  check.valid = expect == f["response"];
  return check;
}

}  // namespace emu
}  // namespace laam
