// The job list: manifests, folders, ids and shards.
#include "batch/job_list.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

namespace bodyskin::batch {
namespace {

namespace fs = std::filesystem;

class JobList : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("bodyskin_joblist_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string write(const std::string& name, const std::string& text) {
    const fs::path p = dir_ / name;
    fs::create_directories(p.parent_path());
    std::ofstream(p) << text;
    return p.string();
  }
  fs::path dir_;
};

TEST_F(JobList, ManifestRowsOverrideTheDefaults) {
  write("a.ply", "");
  const std::string m = write("list.csv",
                              "scan,subject_id,units,up,patch_size,formats\n"
                              "a.ply,S01,cm,y,40,step;stl\n"
                              "# a comment\n"
                              "\n"
                              "\"b,1.ply\",,,,,\n");
  ScanSettings defaults;
  defaults.formats = {"glb"};
  auto jobs = expand_inputs({m}, defaults, (dir_ / "out").string());
  ASSERT_TRUE(jobs.ok()) << jobs.error().message;
  ASSERT_EQ(jobs->size(), 2u);
  const ScanJob& a = (*jobs)[0];
  EXPECT_EQ(a.id, "S01");
  EXPECT_EQ(a.scan, (dir_ / "a.ply").string());
  EXPECT_EQ(a.settings.units, "cm");
  EXPECT_EQ(a.settings.up, "y");
  EXPECT_EQ(a.settings.patch_size_mm, 40.0);
  EXPECT_EQ(a.settings.formats, (std::vector<std::string>{"step", "stl"}));
  const ScanJob& b = (*jobs)[1];
  EXPECT_EQ(b.index, 1u);
  EXPECT_EQ(b.id, "b_1");  // the stem, made safe as a folder name
  EXPECT_EQ(b.settings.units, "auto");
  EXPECT_EQ(b.settings.formats, defaults.formats);
}

TEST_F(JobList, ManifestErrorsNameFileAndLine) {
  const auto error_of = [&](const std::string& text) {
    auto jobs = expand_inputs({write("m.csv", text)}, {}, (dir_ / "out").string());
    return jobs.ok() ? std::string("(none)") : jobs.error().message;
  };
  EXPECT_NE(error_of("scan,colour\na.ply,red\n").find("m.csv: line 1: unknown column 'colour'"),
            std::string::npos);
  EXPECT_NE(error_of("scan,units\na.ply,ft\n").find("line 2: units 'ft'"), std::string::npos);
  EXPECT_NE(error_of("scan,up\na.ply,x\n").find("line 2: up 'x'"), std::string::npos);
  EXPECT_NE(error_of("scan,patch_size\na.ply,2\n").find("line 2: patch_size '2'"),
            std::string::npos);
  EXPECT_NE(error_of("scan,formats\na.ply,step;pdf\n").find("line 2: unknown format 'pdf'"),
            std::string::npos);
  EXPECT_NE(error_of("scan,units\na.ply\n").find("line 2: 1 fields, the header has 2"),
            std::string::npos);
  EXPECT_NE(error_of("scan,subject_id\na.ply,S1\nb.ply,S1\n").find("'S1' is given twice"),
            std::string::npos);
}

TEST_F(JobList, FoldersAreSearchedInPathOrderAndSkipOutdirAndManifests) {
  write("scans/b/x.PLY", "");
  write("scans/a/x.xyz", "");
  write("scans/a/notes.md", "");
  write("scans/points.csv", "x,y,z\n1,2,3\n");
  write("scans/list.csv", "scan\nb/x.PLY\n");
  write("scans/out/old/old.stl", "");
  auto jobs = expand_inputs({(dir_ / "scans").string()}, {}, (dir_ / "scans" / "out").string());
  ASSERT_TRUE(jobs.ok()) << jobs.error().message;
  ASSERT_EQ(jobs->size(), 3u);
  EXPECT_EQ((*jobs)[0].scan, (dir_ / "scans/a/x.xyz").string());
  EXPECT_EQ((*jobs)[0].id, "x");
  EXPECT_EQ((*jobs)[1].scan, (dir_ / "scans/b/x.PLY").string());
  EXPECT_EQ((*jobs)[1].id, "x-2");  // same stem: deduplicated in input order
  EXPECT_EQ((*jobs)[2].id, "points");
}

TEST_F(JobList, MissingInputIsAnInputError) {
  auto jobs = expand_inputs({(dir_ / "nope.ply").string()}, {}, dir_.string());
  ASSERT_FALSE(jobs.ok());
  EXPECT_EQ(jobs.error().code, ExitCode::kInput);
  EXPECT_NE(jobs.error().message.find("nope.ply: no such file or folder"), std::string::npos);
}

TEST(AssignIds, UnsafeReservedAndRepeatedIds) {
  auto ids =
      assign_ids({"a b", "a b", "a_b-2", "../x", "summary.csv", ""}, std::vector<bool>(6, false));
  ASSERT_TRUE(ids.ok());
  EXPECT_EQ(*ids,
            (std::vector<std::string>{"a_b", "a_b-2", "a_b-2-2", "_._x", "_summary.csv", "scan"}));
}

TEST(Formats, AliasesAndErrors) {
  auto f = parse_formats("STP,iges,glb,stl,step", ',');
  ASSERT_TRUE(f.ok());
  EXPECT_EQ(*f, (std::vector<std::string>{"step", "igs", "glb", "stl"}));
  EXPECT_TRUE(parse_formats("none", ',')->empty());
  EXPECT_EQ(parse_formats("step,", ',').error().code, ExitCode::kUsage);
}

TEST(Shards, PartitionTheListInBalancedStableSubsets) {
  std::vector<ScanJob> jobs(10);
  for (std::size_t i = 0; i < jobs.size(); ++i) jobs[i].index = i;
  std::vector<int> seen(10, 0);
  for (std::size_t k = 1; k <= 3; ++k) {
    const auto part = select_shard(jobs, *parse_shard(std::to_string(k) + "/3"));
    EXPECT_GE(part.size(), 3u);
    for (const ScanJob& j : part) ++seen[j.index];
  }
  EXPECT_EQ(seen, std::vector<int>(10, 1));
  for (const char* bad : {"0/2", "3/2", "2", "a/b", "1.5/2", "1/0"}) {
    EXPECT_EQ(parse_shard(bad).error().code, ExitCode::kUsage) << bad;
  }
}

TEST(CsvLine, QuotesAndSpaces) {
  EXPECT_EQ(split_csv_line(" a , \"b,\"\"c\"\"\" ,,d\r"),
            (std::vector<std::string>{"a", "b,\"c\"", "", "d"}));
}

}  // namespace
}  // namespace bodyskin::batch
