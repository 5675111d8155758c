// Overload: when max_queued_steps control steps already wait for a worker, a write that
// would run another step is refused with 503 overloaded and Retry-After, storing nothing;
// writes that do not step and every read carry on, and a read of setpoints never waits
// for the solve in progress.
#include <condition_variable>
#include <mutex>
#include <thread>

#include "tests/api/api_fixture.h"

namespace heatmpc::testing {
namespace {

// Holds every control step on its worker until Release().
class Gate {
 public:
  void Hold() {
    std::unique_lock<std::mutex> lock(mutex_);
    ++held_;
    changed_.notify_all();
    changed_.wait(lock, [this] { return open_; });
  }
  // Waits (bounded) until n steps are held; false when they never came.
  bool WaitHeld(int n) {
    std::unique_lock<std::mutex> lock(mutex_);
    return changed_.wait_for(lock, std::chrono::seconds(30), [&] { return held_ >= n; });
  }
  void Release() {
    std::lock_guard<std::mutex> lock(mutex_);
    open_ = true;
    changed_.notify_all();
  }

 private:
  std::mutex mutex_;
  std::condition_variable changed_;
  int held_ = 0;
  bool open_ = false;
};

class Overload : public ApiFixture {
 protected:
  void SetUp() override {
    step_workers_ = 1;
    max_queued_steps_ = 1;
    ApiFixture::SetUp();
    for (const char* id : {"a", "b", "c"}) {
      HouseConfig h = DefaultHouse();
      h.id = id;
      ASSERT_EQ(Call("POST", "/api/v1/houses", HouseToJson(h)).status, 201);
    }
  }
  void TearDown() override {
    gate_.Release();
    for (std::thread& t : threads_) t.join();
    FakeControlEngine::on_step = nullptr;
    ApiFixture::TearDown();
  }
  // Posts a sample of house id on a thread of its own (it waits for its step).
  void PostInBackground(const std::string& id, int64_t t, int* status) {
    threads_.emplace_back([this, id, t, status] {
      *status = Call("POST", "/api/v1/houses/" + id + "/measurements", Sample(t, 19.0)).status;
    });
  }
  bool WaitQueued(int n) {
    for (int i = 0; i < 30000 && service_->queued_steps() < n; ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    return service_->queued_steps() >= n;
  }
  Gate gate_;
  std::vector<std::thread> threads_;
};

TEST_F(Overload, AWriteThatWouldStepBeyondTheQueueBoundIs503WithRetryAfterAndStoresNothing) {
  // House c has stepped its first slot (no gate yet).
  ASSERT_EQ(Call("POST", "/api/v1/houses/c/measurements", Sample(kT0, 19.0)).status, 200);
  FakeControlEngine::on_step = [this] { gate_.Hold(); };
  int status_a = 0, status_b = 0;
  PostInBackground("a", kT0, &status_a);  // its step holds the only worker
  ASSERT_TRUE(gate_.WaitHeld(1));
  PostInBackground("b", kT0, &status_b);  // its step waits for the worker: the queue is full
  ASSERT_TRUE(WaitQueued(1));

  const api::Response refused =
      Call("POST", "/api/v1/houses/c/measurements", Sample(kT0 + 900, 19.0));
  EXPECT_EQ(refused.status, 503) << refused.body;
  EXPECT_EQ(Json(refused)["error"]["code"], "overloaded");
  ASSERT_EQ(refused.headers.count("Retry-After"), 1u);
  EXPECT_EQ(refused.headers.at("Retry-After"), "5");
  // Nothing of the refused sample was stored: the house's clock has not moved.
  nlohmann::json house = Json(Call("GET", "/api/v1/houses/c"));
  EXPECT_EQ(house["status"]["last_measurement"], FormatTime(kT0)) << house.dump();
  // An explicit step of a new slot is refused alike.
  EXPECT_EQ(Call("POST", "/api/v1/houses/c/control/step",
                 nlohmann::json{{"time", FormatTime(kT0 + 900)}}.dump())
                .status,
            503);
  // A sample that opens no new slot needs no solver: accepted.
  EXPECT_EQ(Call("POST", "/api/v1/houses/c/measurements", Sample(kT0 + 60, 19.5)).status, 200);
  // Reads never wait for the solve in progress nor are refused: house a is mid-step.
  EXPECT_EQ(Call("GET", "/api/v1/houses/a/setpoints").status, 200);
  EXPECT_EQ(Call("GET", "/api/v1/houses/c/setpoints").status, 200);
  EXPECT_NE(Call("GET", "/metrics").body.find("heatmpc_overload_refusals_total 2"),
            std::string::npos);

  gate_.Release();
  for (std::thread& t : threads_) t.join();
  threads_.clear();
  EXPECT_EQ(status_a, 200);
  EXPECT_EQ(status_b, 200) << "a step admitted to the queue runs when a worker is free";
  // Sent again after the queue drained, the refused sample is accepted and steps.
  const api::Response again =
      Call("POST", "/api/v1/houses/c/measurements", Sample(kT0 + 900, 19.0));
  ASSERT_EQ(again.status, 200) << again.body;
  EXPECT_EQ(Json(again)["control_steps_run"], 1);
}

TEST_F(Overload, BelowTheBoundAStepWaitsForItsWorkerInsteadOfBeingRefused) {
  max_queued_steps_ = 2;
  Open();
  FakeControlEngine::on_step = [this] { gate_.Hold(); };
  int status_a = 0, status_b = 0;
  PostInBackground("a", kT0, &status_a);
  ASSERT_TRUE(gate_.WaitHeld(1));
  PostInBackground("b", kT0, &status_b);
  ASSERT_TRUE(WaitQueued(1));
  int status_c = 0;
  PostInBackground("c", kT0, &status_c);  // one waits, the bound is two: admitted
  ASSERT_TRUE(WaitQueued(2));
  gate_.Release();
  for (std::thread& t : threads_) t.join();
  threads_.clear();
  EXPECT_EQ(status_a, 200);
  EXPECT_EQ(status_b, 200);
  EXPECT_EQ(status_c, 200);
}

TEST_F(Overload, WithNoRoomToWaitAStepRunsWhenAWorkerIsFreeAndIsRefusedWhenNone) {
  max_queued_steps_ = 0;
  Open();
  ASSERT_EQ(Call("POST", "/api/v1/houses/c/measurements", Sample(kT0, 19.0)).status, 200)
      << "an idle worker takes the step: nothing waits";
  FakeControlEngine::on_step = [this] { gate_.Hold(); };
  int status_a = 0;
  PostInBackground("a", kT0, &status_a);
  ASSERT_TRUE(gate_.WaitHeld(1));
  EXPECT_EQ(Call("POST", "/api/v1/houses/b/measurements", Sample(kT0, 19.0)).status, 503);
  gate_.Release();
  for (std::thread& t : threads_) t.join();
  threads_.clear();
  EXPECT_EQ(status_a, 200);
  EXPECT_EQ(Call("POST", "/api/v1/houses/b/measurements", Sample(kT0, 19.0)).status, 200);
}

}  // namespace
}  // namespace heatmpc::testing
