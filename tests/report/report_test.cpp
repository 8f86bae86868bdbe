// The report module: the writer's keys stage by stage, and the reader of the figures that a
// report and a batch result share. The whole reports of real runs are validated against
// report.schema.json in the CLI tests (tests/cli: expect_valid_report).
#include "report/report.h"

#include <gtest/gtest.h>

#include "report/report_figures.h"

namespace bodyskin {
namespace {

TEST(ReportJson, AScanNotReadHasOnlyTheRunsOwnKeys) {
  ReportContext c;
  c.scan = "scan.ply";
  c.outputs = {"a.step", "b.stl"};
  c.patch_size_mm = 25;
  nlohmann::json j = report_json(c, nullptr);
  EXPECT_EQ(j["scan"], "scan.ply");
  EXPECT_EQ(j["outputs"], (nlohmann::json{"a.step", "b.stl"}));
  EXPECT_EQ(j["patch_size_mm"], 25.0);
  EXPECT_EQ(j["warnings"], nlohmann::json::array());
  EXPECT_EQ(j["timings_ms"], nlohmann::json::object());
  EXPECT_FALSE(j.contains("views"));
  EXPECT_FALSE(j.contains("input_points"));
  report_error("read", input_error("scan.ply: no such file"), j);
  EXPECT_EQ(j["error"]["stage"], "read");
  EXPECT_EQ(j["error"]["exit_code"], 3);
  EXPECT_EQ(j["outputs"], nlohmann::json::array());  // none was written
}

TEST(ReportJson, AFailedRunHasTheFiguresOfTheStagesThatRanAndNoMore) {
  ReconstructRun run;
  run.failure = StageFailure{PipelineStage::kSegment, reconstruct_error("segment: no body")};
  run.result.input_points = 1000;
  run.result.clean.report.kept = 700;
  run.result.segment_figures.slices = 42;
  run.result.timings_ms = {{"axes", 1.0}, {"clean", 2.0}, {"segment", 3.0}};
  ReportContext c;
  c.views = std::vector<std::string>{"v/body_front.png"};
  nlohmann::json j = report_json(c, &run);
  EXPECT_EQ(j["input_points"], 1000);
  EXPECT_EQ(j["input"]["kind"], "points");
  EXPECT_TRUE(j.contains("units_in"));         // axes completed
  EXPECT_EQ(j["clean"]["kept"], 700);          // clean completed
  EXPECT_EQ(j["segmentation"]["slices"], 42);  // a failed segment's figures too
  EXPECT_FALSE(j.contains("landmarks_mm"));    // segment did not complete
  EXPECT_FALSE(j.contains("segments"));
  EXPECT_FALSE(j.contains("area_m2"));
  EXPECT_EQ(j["timings_ms"].size(), 3u);
  EXPECT_EQ(j["views"], (nlohmann::json{"v/body_front.png"}));
  report_error("segment", run.failure->error, j);
  EXPECT_EQ(j["views"], nlohmann::json::array());  // no picture was written either
  EXPECT_EQ(j["error"]["exit_code"], 5);
}

TEST(ReportFigures, WhatIsPutIsReadBackExactly) {
  SurfaceFigures f;
  f.area_m2 = 0.1 + 0.2;
  f.volume_m3 = 0.05511;
  f.patch_count = 1372;
  f.watertight = true;
  for (int s = 0; s < kSegmentCount; ++s) {
    f.segment_area_m2[s] = 0.01 * (s + 1);
    f.segment_volume_m3[s] = 0.001 * (s + 1);
  }
  nlohmann::json j;
  put_surface_figures(f, j);
  EXPECT_EQ(j["segments"]["left_leg"]["area_m2"], f.segment_area_m2[index_of(Segment::kLeftLeg)]);
  const SurfaceFigures back = read_surface_figures(nlohmann::json::parse(j.dump()));
  EXPECT_EQ(back.area_m2, f.area_m2);
  EXPECT_EQ(back.volume_m3, f.volume_m3);
  EXPECT_EQ(back.patch_count, f.patch_count);
  EXPECT_EQ(back.watertight, f.watertight);
  EXPECT_EQ(back.segment_area_m2, f.segment_area_m2);
  EXPECT_EQ(back.segment_volume_m3, f.segment_volume_m3);
}

TEST(ReportFigures, AMissingOrMistypedFigureThrows) {
  nlohmann::json j;
  put_surface_figures(SurfaceFigures{}, j);
  nlohmann::json no_segment = j;
  no_segment["segments"].erase("head");
  EXPECT_THROW(read_surface_figures(no_segment), nlohmann::json::exception);
  nlohmann::json text_area = j;
  text_area["area_m2"] = "1.5";
  EXPECT_THROW(read_surface_figures(text_area), nlohmann::json::exception);
}

TEST(ReportFigures, AFailuresStageAndTimingsAndNothingElse) {
  const ReportFailure f = read_report_failure(nlohmann::json::parse(
      R"({"error": {"stage": "grid", "exit_code": 5}, "timings_ms": {"axes": 3.5, "x": "y"}})"));
  EXPECT_EQ(f.stage, "grid");
  EXPECT_EQ(f.timings_ms, (nlohmann::json{{"axes", 3.5}}));
  EXPECT_EQ(read_report_failure(nlohmann::json::parse("[1, 2]")).stage, "");
  EXPECT_EQ(read_report_failure(nlohmann::json::parse(R"({"error": "x"})")).stage, "");
}

}  // namespace
}  // namespace bodyskin
