#pragma once
// What the fuzz targets share (docs/fuzzing.md): the default house, a Service with the
// fake engine on a database in a private temporary folder, input splitting, and a check
// that stops the run (a finding) when a parser answers something no input may cause.

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

#include "api/router.h"
#include "core/house/house.h"
#include "service/service.h"

namespace heatmpc::fuzz {

// The fuzz input as text (bytes as they are, NUL included).
inline std::string Text(const uint8_t* data, size_t size) {
  return std::string(reinterpret_cast<const char*>(data), size);
}

// The text before the first '\n' and the rest after it ("" when there is none).
void SplitFirstLine(const std::string& text, std::string* first, std::string* rest);

// A folder of this process's own, created at first use and removed at exit.
const std::string& TempDir();

// Writes text to a file in TempDir() and returns its path (the same path every call).
std::string WriteTempFile(const std::string& name, const std::string& text);

// Prints what went wrong and aborts: libFuzzer saves the input as a crash.
[[noreturn]] void Finding(const std::string& what);

// A Service as the server runs it, with the default house, the fake control engine, a
// fixed wall clock (2023-11-14) and past data accepted (the corpus posts 2021 data), on a
// fresh database; and the REST router over it. Made anew every kInputsPerService inputs so
// what the inputs stored stays small.
class ServiceHarness {
 public:
  static constexpr int kInputsPerService = 500;
  static constexpr int64_t kNowS = 1700000000;
  // The harness for the next input (made anew when due).
  static ServiceHarness& Next();
  service::Service* service() { return service_.get(); }
  const api::Router& router() const { return *router_; }
  ~ServiceHarness();

 private:
  ServiceHarness();
  std::string dir_;
  std::unique_ptr<service::Service> service_;
  std::unique_ptr<api::Router> router_;
};

}  // namespace heatmpc::fuzz
