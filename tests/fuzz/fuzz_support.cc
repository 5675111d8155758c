#include "tests/fuzz/fuzz_support.h"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "api/routes.h"
#include "core/io/house_file.h"
#include "db/store.h"
#include "tests/support/fake_control_engine.h"
#include "tests/support/test_house.h"

namespace heatmpc::fuzz {

void SplitFirstLine(const std::string& text, std::string* first, std::string* rest) {
  const size_t newline = text.find('\n');
  *first = text.substr(0, newline);
  *rest = newline == std::string::npos ? std::string() : text.substr(newline + 1);
}

const std::string& TempDir() {
  // Never destroyed: the exit handler that removes the folder runs after static
  // destructors (it is registered before the static is complete).
  static const std::string* const dir = [] {
    // /dev/shm when there is one: the databases and files are rewritten at every input.
    std::filesystem::path base = std::filesystem::temp_directory_path();
    if (std::filesystem::is_directory("/dev/shm") && access("/dev/shm", W_OK) == 0) {
      base = "/dev/shm";
    }
    const std::filesystem::path path = base / ("heatmpc_fuzz_" + std::to_string(getpid()));
    std::filesystem::create_directories(path);
    std::atexit([] {
      std::error_code ignored;
      std::filesystem::remove_all(TempDir(), ignored);
    });
    return new std::string(path.string());
  }();
  return *dir;
}

std::string WriteTempFile(const std::string& name, const std::string& text) {
  const std::string path = TempDir() + "/" + name;
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(text.data(), static_cast<std::streamsize>(text.size()));
  out.close();
  if (!out) Finding("cannot write " + path);
  return path;
}

void Finding(const std::string& what) {
  std::fprintf(stderr, "FUZZ FINDING: %s\n", what.c_str());
  std::fflush(stderr);
  std::abort();
}

ServiceHarness& ServiceHarness::Next() {
  static std::unique_ptr<ServiceHarness> harness;
  static int inputs = 0;
  if (!harness || ++inputs >= kInputsPerService) {
    harness.reset();  // closes the old database before its folder goes
    harness.reset(new ServiceHarness());
    inputs = 0;
  }
  return *harness;
}

ServiceHarness::ServiceHarness() {
  static int counter = 0;
  dir_ = TempDir() + "/service_" + std::to_string(counter++);
  std::filesystem::create_directories(dir_);
  service::ServiceOptions options;
  options.now_s = [] { return kNowS; };
  options.accept_past_data = true;
  options.step_workers = 1;
  auto store = db::Store::Open(dir_ + "/db.sqlite");
  if (!store.ok()) Finding("cannot open the database: " + store.status().message());
  service_ = std::make_unique<service::Service>(options, std::move(store).value(),
                                                testing::FakeControlEngineFactory());
  if (Status s = service_->LoadStoredHouses(); !s.ok()) Finding("LoadStoredHouses: " + s.message());
  const HouseConfig& house = testing::DefaultHouse();
  if (Status s = service_->AddHouse(house, HouseToJson(house)); !s.ok()) {
    Finding("AddHouse: " + s.message());
  }
  api::ApiOptions api_options;
  api_options.write_token = "secret";
  api_options.max_body_bytes = 64 * 1024;
  api_options.web_static_dir = testing::SourcePath("web-static");
  router_ = api::BuildRouter(service_.get(), api_options);
}

ServiceHarness::~ServiceHarness() {
  router_.reset();
  service_.reset();
  std::error_code ignored;
  std::filesystem::remove_all(dir_, ignored);
}

}  // namespace heatmpc::fuzz
