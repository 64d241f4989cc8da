// laam::loadRwsPassword (rws_client.hpp): the RWS password from a file or the environment, so
// that it is never on the ROS parameter server, in a launch file or on a command line.
#include <sys/stat.h>

#include <cstdlib>
#include <fstream>
#include <stdexcept>
#include <string>

#include "laam_correction/abb/rws_password.hpp"

namespace laam {

std::string loadRwsPassword(const std::string& password_file, const char* env_var) {
  if (!password_file.empty()) {
    struct stat st {};
    if (::stat(password_file.c_str(), &st) != 0 || !S_ISREG(st.st_mode))
      throw std::runtime_error("RWS password file '" + password_file + "' is not a readable regular file");
    if (st.st_size > 4096) throw std::runtime_error("RWS password file '" + password_file + "' is larger than 4 KiB");
    std::ifstream in(password_file);
    std::string line;
    if (!in || !std::getline(in, line))
      throw std::runtime_error("RWS password file '" + password_file + "' cannot be read or is empty");
    while (!line.empty() && (line.back() == '\r' || line.back() == '\n')) line.pop_back();
    if (line.empty()) throw std::runtime_error("RWS password file '" + password_file + "' has an empty first line");
    return line;
  }
  if (env_var) {
    if (const char* v = std::getenv(env_var); v && *v) return v;
  }
  return "robotics";
}

}  // namespace laam
