#include "server/token.h"

#include <fcntl.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

namespace heatmpc::cli {

StatusOr<std::string> ReadTokenFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) return Unavailable("cannot read token file " + path);
  std::stringstream text;
  text << in.rdbuf();
  std::string token = text.str();
  while (!token.empty() && std::isspace(static_cast<unsigned char>(token.back()))) token.pop_back();
  if (token.empty()) return InvalidArgument("token file " + path + " is empty");
  return token;
}

StatusOr<TokenSource> LoadOrCreateToken(const std::string& data_dir) {
  if (const char* env = std::getenv("HEATMPC_TOKEN"); env != nullptr && *env != '\0') {
    return TokenSource{env, "HEATMPC_TOKEN", false};
  }
  const std::string path = data_dir + "/token";
  if (access(path.c_str(), F_OK) == 0) {
    auto token = ReadTokenFile(path);
    if (!token.ok()) return token.status();
    return TokenSource{*token, path, false};
  }
  unsigned char bytes[32];
  std::FILE* random = std::fopen("/dev/urandom", "rb");
  if (random == nullptr || std::fread(bytes, 1, sizeof bytes, random) != sizeof bytes) {
    if (random) std::fclose(random);
    return Unavailable("cannot read /dev/urandom");
  }
  std::fclose(random);
  std::string token;
  char hex[3];
  for (unsigned char b : bytes) {
    std::snprintf(hex, sizeof hex, "%02x", b);
    token += hex;
  }
  const int fd = open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL, 0600);
  if (fd < 0) return Unavailable("cannot create token file " + path);
  const std::string line = token + "\n";
  const bool written = write(fd, line.data(), line.size()) == static_cast<ssize_t>(line.size());
  fsync(fd);
  close(fd);
  if (!written) return Unavailable("cannot write token file " + path);
  return TokenSource{token, path, true};
}

}  // namespace heatmpc::cli
