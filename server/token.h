#pragma once
// The write token: HEATMPC_TOKEN, or DIR/token (created on first start with 32 random
// bytes as hex, mode 0600, never overwritten).

#include <string>

#include "core/common/status.h"

namespace heatmpc::cli {

struct TokenSource {
  std::string token;
  std::string origin;  // "HEATMPC_TOKEN" or the file path
  bool created = false;
};

StatusOr<TokenSource> LoadOrCreateToken(const std::string& data_dir);
// Reads a token file (trimmed); an unreadable or empty file is an error.
StatusOr<std::string> ReadTokenFile(const std::string& path);

}  // namespace heatmpc::cli
