// Result files and summaries.
#include "batch/scan_result.h"

#include <gtest/gtest.h>

#include <algorithm>

namespace bodyskin::batch {
namespace {

ScanResult sample_ok() {
  ScanResult r;
  r.index = 3;
  r.id = "S01";
  r.scan = "scans/s01.ply";
  r.status = "ok";
  r.figures.area_m2 = 0.1 + 0.2;  // a double whose shortest text has 17 digits
  r.figures.volume_m3 = 0.05511;
  r.figures.patch_count = 1372;
  r.figures.watertight = true;
  r.figures.segment_area_m2[0] = 0.3321;
  r.wall_ms = 812.5;
  r.timings_ms = {{"read", 95.0}, {"clean", 75.0}};
  r.outputs = {"report.json", "S01.stl"};
  r.options = {"--units", "auto"};
  return r;
}

TEST(ScanResult, JsonRoundTrip) {
  const ScanResult r = sample_ok();
  auto back = scan_result_from_json(nlohmann::json::parse(to_json(r).dump()));
  ASSERT_TRUE(back.ok()) << back.error().message;
  EXPECT_EQ(to_json(*back), to_json(r));
  EXPECT_EQ(back->figures.area_m2,
            r.figures.area_m2);  // exact: the figures survive a resume unchanged
}

TEST(ScanResult, TruncatedJsonIsAnError) {
  nlohmann::json j = to_json(sample_ok());
  j.erase("options");
  EXPECT_FALSE(scan_result_from_json(j).ok());
}

TEST(Summary, CsvRowsOneLineEachWithExactFigures) {
  const ScanResult ok = sample_ok();
  ScanResult bad;
  bad.index = 4;
  bad.id = "S02";
  bad.scan = "scans/s02.ply";
  bad.status = "failed";
  bad.exit_code = 3;
  bad.error = "s02.ply: line 7: \"x\", expected a number\nsecond line";
  bad.stage = "read";
  const std::string csv = summary_csv({&ok, &bad});
  const auto lines = std::count(csv.begin(), csv.end(), '\n');
  EXPECT_EQ(lines, 3);
  EXPECT_EQ(csv.rfind("index,subject,scan,status,exit_code,error,stage,area_m2,", 0), 0u);
  EXPECT_NE(csv.find("\n3,S01,scans/s01.ply,ok,0,,,0.30000000000000004,0.05511,1372,true,0.3321,"),
            std::string::npos);
  EXPECT_NE(csv.find("\n4,S02,scans/s02.ply,failed,3,\"s02.ply: line 7: \"\"x\"\", expected a "
                     "number second line\",read,,,"),
            std::string::npos);
  EXPECT_NE(csv.find(",812.5,170\n"), std::string::npos);  // wall time, sum of the stages
}

TEST(Summary, JsonlStartsEveryLineWithTheIndex) {
  const ScanResult ok = sample_ok();
  const std::string jsonl = summary_jsonl({&ok});
  EXPECT_EQ(jsonl.rfind("{\"index\":3,\"subject\":\"S01\"", 0), 0u);
  const auto j = nlohmann::json::parse(jsonl);
  EXPECT_EQ(j["segments"]["head"]["area_m2"].get<double>(), 0.3321);
  EXPECT_EQ(j["reconstruct_ms"].get<double>(), 170.0);
}

// Issue 13, 7: a failed worker's report names the stage that failed; the summary carries it.
TEST(ScanResult, AFailedRunsReportGivesTheStageAndItsTimings) {
  ScanResult r;
  r.status = "failed";
  take_failure_figures(nlohmann::json::parse(R"({"error": {"stage": "segment", "exit_code": 5,
      "message": "box.ply: segment: ..."}, "timings_ms": {"axes": 1.5, "clean": 20}})"),
                       r);
  EXPECT_EQ(r.stage, "segment");
  EXPECT_EQ(r.timings_ms, nlohmann::json::parse(R"({"axes": 1.5, "clean": 20})"));
  const auto row = nlohmann::json::parse(summary_jsonl({&r}));
  EXPECT_EQ(row["stage"], "segment");
  EXPECT_EQ(row["reconstruct_ms"].get<double>(), 21.5);
  auto back = scan_result_from_json(to_json(r));
  ASSERT_TRUE(back.ok()) << back.error().message;
  EXPECT_EQ(back->stage, "segment");
  // No report (a crash), or not one of a failure: nothing is taken.
  for (const char* text : {"", "[1]", R"({"error": {"stage": 3}})", R"({"area_m2": 1})"}) {
    ScanResult none;
    take_failure_figures(nlohmann::json::parse(text, nullptr, false), none);
    EXPECT_EQ(none.stage, "") << text;
    EXPECT_EQ(none.timings_ms, nlohmann::json::object()) << text;
  }
  // A result written before the stage was kept reads back without one.
  nlohmann::json old = to_json(r);
  old.erase("stage");
  auto read = scan_result_from_json(old);
  ASSERT_TRUE(read.ok()) << read.error().message;
  EXPECT_EQ(read->stage, "");
}

}  // namespace
}  // namespace bodyskin::batch
