// The job list: manifests, folders, ids and shards.
#include "batch/job_list.h"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>

#include "batch/scan_key.h"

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

// Units and up as the CLI reads them (parse_units, parse_up_axis), written as it takes them.
TEST_F(JobList, ManifestUnitsAndUpAreTheCommandLines) {
  write("a.ply", "");
  const std::string m = write("list.csv",
                              "scan,subject_id,units,up\n"
                              "a.ply,A,MM,+Z\n"
                              "a.ply,B,m,-Y\n");
  auto jobs = expand_inputs({m}, {}, (dir_ / "out").string());
  ASSERT_TRUE(jobs.ok()) << jobs.error().message;
  ASSERT_EQ(jobs->size(), 2u);
  EXPECT_EQ((*jobs)[0].settings.units, "mm");
  EXPECT_EQ((*jobs)[0].settings.up, "z");
  EXPECT_EQ((*jobs)[1].settings.units, "m");
  EXPECT_EQ((*jobs)[1].settings.up, "-y");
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

TEST_F(JobList, GivenIdsAreNeverTakenByGeneratedOnes) {
  // Issue 11, point 5: the user's "s1-2" went to the second copy of s1.
  const std::string m = write("m.csv", "scan,subject_id\ns1.ply,\ns1.ply,\ns2.ply,s1-2\n");
  auto jobs = expand_inputs({m}, {}, (dir_ / "out").string());
  ASSERT_TRUE(jobs.ok()) << jobs.error().message;
  ASSERT_EQ(jobs->size(), 3u);
  EXPECT_EQ((*jobs)[0].id, "s1");
  EXPECT_EQ((*jobs)[1].id, "s1-3");
  EXPECT_EQ((*jobs)[2].id, "s1-2");
  EXPECT_EQ((*jobs)[2].scan, (dir_ / "s2.ply").string());
}

TEST_F(JobList, SubjectIdsAreKeptAsGivenOrRefusedWithTheRule) {
  const auto error_of = [&](const std::string& id) {
    auto jobs = expand_inputs({write("m.csv", "scan,subject_id\na.ply," + id + "\n")}, {},
                              (dir_ / "out").string());
    return jobs.ok() ? std::string("(none)") : jobs.error().message;
  };
  const std::string long_id(300, 'a');
  EXPECT_NE(error_of(long_id).find("m.csv: line 2: subject_id '" + long_id +
                                   "' is 300 bytes long, more than 200 (an id is 1 to 200 bytes"),
            std::string::npos)
      << error_of(long_id);
  EXPECT_NE(error_of("S 01").find("line 2: subject_id 'S 01' has ' '"), std::string::npos);
  EXPECT_NE(error_of("a/b").find("has '/'"), std::string::npos);
  EXPECT_NE(error_of(".hidden").find("starts with '.'"), std::string::npos);
  EXPECT_NE(error_of("summary.csv").find("summary files"), std::string::npos);
  EXPECT_NE(error_of("J\xf6rg").find("is not valid UTF-8 (byte 1)"), std::string::npos);
  EXPECT_EQ(error_of(std::string(200, 'a')), "(none)");
  // Two accents ("Zo\u00eb", "Zo\u00e9") are two subjects (they were both "Zo__" and
  // "given twice"); so are the NFC and NFD forms of one: ids are compared byte for byte.
  const std::string nfc = "Zo\xc3\xab", nfd = "Zoe\xcc\x88", acute = "Zo\xc3\xa9";
  auto jobs = expand_inputs({write("z.csv", "scan,subject_id\na.ply," + nfc + "\nb.ply," + acute +
                                                "\nc.ply," + nfd + "\n")},
                            {}, (dir_ / "out").string());
  ASSERT_TRUE(jobs.ok()) << jobs.error().message;
  EXPECT_EQ((*jobs)[0].id, nfc);
  EXPECT_EQ((*jobs)[1].id, acute);
  EXPECT_EQ((*jobs)[2].id, nfd);
  // The same id twice names both rows.
  EXPECT_NE(error_of(nfc).find("(none)"), std::string::npos);
  auto twice =
      expand_inputs({write("t.csv", "scan,subject_id\na.ply," + nfc + "\nb.ply," + nfc + "\n")}, {},
                    (dir_ / "out").string());
  ASSERT_FALSE(twice.ok());
  EXPECT_NE(twice.error().message.find("is given twice (" + (dir_ / "t.csv").string() +
                                       ": line 2 and " + (dir_ / "t.csv").string() + ": line 3)"),
            std::string::npos)
      << twice.error().message;
}

TEST_F(JobList, GeneratedIdsKeepLettersAndFitAFileName) {
  auto ids = assign_ids({"Zo\xc3\xab", std::string(300, 'x'), "J\xf6rg"}, {false, false, false});
  ASSERT_TRUE(ids.ok());
  EXPECT_EQ((*ids)[0], "Zo\xc3\xab");
  EXPECT_LE((*ids)[1].size(), kMaxIdBytes);
  EXPECT_EQ(invalid_id_reason((*ids)[1]), std::nullopt);
  EXPECT_EQ((*ids)[2], "J_rg");  // not UTF-8: the byte replaced
}

TEST_F(JobList, NanAndInfInAManifestAreUsageErrorsAtTheirLine) {
  for (const char* cell : {"nan", "inf", "-inf", "NaN", "infinity"}) {
    for (const char* column : {"patch_size", "min_intensity"}) {
      auto jobs = expand_inputs(
          {write("m.csv", std::string("scan,") + column + "\na.ply,40\nb.ply," + cell + "\n")}, {},
          (dir_ / "out").string());
      ASSERT_FALSE(jobs.ok()) << column << " " << cell;
      EXPECT_EQ(jobs.error().code, ExitCode::kUsage) << column << " " << cell;
      EXPECT_NE(jobs.error().message.find("m.csv: line 3: " + std::string(column) + " '" + cell +
                                          "' is not a finite number"),
                std::string::npos)
          << jobs.error().message;
    }
  }
}

TEST_F(JobList, SpreadsheetManifestsWithBomSemicolonsOrTabs) {
  write("a.ply", "");
  for (const std::string& text :
       {std::string("\xEF\xBB\xBFscan,subject_id,formats\na.ply,S1,\"step;stl\"\n"),
        std::string("\xEF\xBB\xBFscan;subject_id;formats\na.ply;S1;\"step;stl\"\n"),
        std::string("scan;subject_id;formats\r\na.ply;S1;step,stl\r\n"),
        std::string("scan\tsubject_id\tformats\na.ply\tS1\tstep;stl\n")}) {
    const std::string m = write("sheet.csv", text);
    EXPECT_TRUE(is_manifest(m)) << text;
    auto jobs = expand_inputs({m}, {}, (dir_ / "out").string());
    ASSERT_TRUE(jobs.ok()) << jobs.error().message << "\n" << text;
    ASSERT_EQ(jobs->size(), 1u) << text;
    EXPECT_EQ((*jobs)[0].id, "S1") << text;
    EXPECT_EQ((*jobs)[0].scan, (dir_ / "a.ply").string()) << text;
    EXPECT_EQ((*jobs)[0].settings.formats, (std::vector<std::string>{"step", "stl"})) << text;
  }
  EXPECT_FALSE(is_manifest(write("points.csv", "\xEF\xBB\xBFx;y;z\n1;2;3\n")));
}

TEST_F(JobList, AFifoIsNeverOpenedAsAManifest) {
  // open() of a FIFO blocks until a writer comes: is_manifest must not open it.
  const fs::path fifo = dir_ / "x.csv";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  EXPECT_FALSE(is_manifest(fifo.string()));
  auto jobs = expand_inputs({fifo.string()}, {}, (dir_ / "out").string());
  ASSERT_TRUE(jobs.ok());
  ASSERT_EQ(jobs->size(), 1u);  // a scan, which the batch then refuses without opening it
  auto key = scan_key(fifo.string());
  ASSERT_FALSE(key.ok());
  EXPECT_EQ(key.error().code, ExitCode::kInput);
  EXPECT_NE(key.error().message.find("x.csv: a FIFO, not a regular file"), std::string::npos)
      << key.error().message;
}

TEST_F(JobList, FoldersLeaveOutWhatAnEarlierBatchWrote) {
  // An earlier batch's OUTDIR inside the scans' folder, and a scan of the user's in one of
  // its id folders (a folder-per-subject layout).
  write("scans/anna.ply", "");
  write("scans/old/.lock-summary", "");
  write("scans/old/summary.csv", "index,subject,scan\n");
  write("scans/old/summary.jsonl", "");
  write("scans/old/anna/result.json", R"({"outputs": ["report.json", "anna.stl", "anna.gltf"]})");
  write("scans/old/anna/anna.stl", "");
  write("scans/old/anna/anna.gltf", "");
  write("scans/old/anna/anna.bin", "");
  write("scans/old/anna/log.txt", "");
  write("scans/old/anna/anna.obj.tmp-123-0", "");
  write("scans/old/anna/raw.xyz", "");
  auto jobs = expand_inputs({(dir_ / "scans").string()}, {}, (dir_ / "out").string());
  ASSERT_TRUE(jobs.ok()) << jobs.error().message;
  std::vector<std::string> scans;
  for (const ScanJob& j : *jobs) scans.push_back(fs::path(j.scan).filename().string());
  EXPECT_EQ(scans, (std::vector<std::string>{"anna.ply", "raw.xyz"}));
}

TEST_F(JobList, ScanKeyIsContentNotTime) {
  const std::string a = write("a.xyz", "1 2 3\n"), b = write("b.xyz", "1 2 3\n");
  auto ka = scan_key(a), kb = scan_key(b);
  ASSERT_TRUE(ka.ok() && kb.ok());
  EXPECT_EQ(ka->hash, kb->hash);
  EXPECT_EQ(ka->size, 6u);
  EXPECT_NE(ka->path, kb->path);
  fs::last_write_time(a, fs::file_time_type::clock::now() - std::chrono::hours(1));
  EXPECT_EQ(*scan_key(a), *ka);
  write("a.xyz", "1 2 4\n");
  EXPECT_NE(scan_key(a)->hash, ka->hash);
  EXPECT_EQ(scan_key((dir_ / "none.xyz").string()).error().code, ExitCode::kInput);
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
