#include "api/router.h"

#include <gtest/gtest.h>

#include "api/http_types.h"

namespace heatmpc::api {
namespace {

TEST(ApiRouter, PatternsMatchSegmentsAndTheRest) {
  PathParams p;
  EXPECT_TRUE(MatchPattern("/api/v1/houses/{house}/setpoints", "/api/v1/houses/h1/setpoints", &p));
  EXPECT_EQ(p["house"], "h1");
  EXPECT_FALSE(MatchPattern("/api/v1/houses/{house}", "/api/v1/houses/h1/setpoints", &p));
  EXPECT_FALSE(MatchPattern("/api/v1/houses/{house}", "/api/v1/houses/", &p));
  EXPECT_TRUE(MatchPattern("/static/{path+}", "/static/a/b.js", &p));
  EXPECT_EQ(p["path"], "a/b.js");
  EXPECT_FALSE(MatchPattern("/static/{path+}", "/static/", &p));
}

TEST(ApiRouter, TokensCompareExactly) {
  EXPECT_TRUE(TokensEqual("abc", "abc"));
  EXPECT_FALSE(TokensEqual("abd", "abc"));
  EXPECT_FALSE(TokensEqual("abcd", "abc"));
  EXPECT_FALSE(TokensEqual("ab", "abc"));
  EXPECT_FALSE(TokensEqual("", ""));  // an empty expected token refuses everything
}

TEST(ApiErrors, StatusCodesMapToHttpAndKeepReasonAndField) {
  struct Case {
    Status status;
    int http;
    const char* code;
  };
  const Case cases[] = {
      {InvalidArgument("x").WithReason("out_of_range").WithField("/a"), 422, "out_of_range"},
      {Malformed("x"), 400, "malformed"},
      {NotFound("x"), 404, "not_found"},
      {FailedPrecondition("x").WithReason("slot_already_stepped"), 409, "slot_already_stepped"},
      {ResourceExhausted("x").WithReason("too_many_samples"), 413, "too_many_samples"},
      {Unavailable("x"), 503, "unavailable"},
      {Internal("x"), 500, "internal"},
  };
  for (const Case& c : cases) {
    const ApiError e = ErrorFromStatus(c.status);
    EXPECT_EQ(e.status, c.http) << c.code;
    EXPECT_EQ(e.code, c.code);
    EXPECT_EQ(e.field, c.status.field());
  }
  ApiError error;
  EXPECT_TRUE(CheckJsonContentType("application/json; charset=utf-8", &error));
  EXPECT_FALSE(CheckJsonContentType("text/json", &error));
  EXPECT_EQ(error.status, 415);
}

}  // namespace
}  // namespace heatmpc::api
