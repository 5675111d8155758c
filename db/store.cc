#include "db/store.h"

#include "db/sqlite/connections.h"
#include "db/sqlite/stores.h"

namespace heatmpc::db {

StatusOr<std::unique_ptr<Store>> Store::Open(const std::string& path, const StoreOptions& options) {
  std::unique_ptr<Store> store(new Store());
  auto connections = sqlite::Connections::Open(path, options.read_connections);
  if (!connections.ok()) return connections.status();
  store->connections_ = std::move(connections).value();
  if (options.max_page_count > 0) {
    if (Status st = store->SetMaxPageCount(options.max_page_count); !st.ok()) return st;
  }
  sqlite::Connections* c = store->connections_.get();
  store->houses_ = std::make_unique<sqlite::SqliteHouseStore>(c);
  store->samples_ = std::make_unique<sqlite::SqliteSampleStore>(c);
  store->steps_ = std::make_unique<sqlite::SqliteStepStore>(c);
  store->forecasts_ = std::make_unique<sqlite::SqliteForecastStore>(c);
  return store;
}

// The stores hold a pointer to the connections: they go first.
Store::~Store() {
  houses_.reset();
  samples_.reset();
  steps_.reset();
  forecasts_.reset();
}

Status Store::SetMaxPageCount(int64_t pages) { return connections_->SetMaxPageCount(pages); }

}  // namespace heatmpc::db
