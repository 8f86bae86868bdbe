#!/usr/bin/env bash
# The test suite under AddressSanitizer (with LeakSanitizer) and UndefinedBehaviorSanitizer,
# in the instrumented build that tools/run-fuzz.sh uses too (tools/sanitizer-build.sh:
# clang, ${BUILD_DIR:-build-asan}). The bodyskin CLI the tests call is built with the
# sanitizers too, so the CLI and corpus tests check it as well. There the tests take their
# smaller inputs where the size adds no coverage (tests/sanitized.h); the Release suite
# runs the full ones.
#
# Left out (ctest -E), as they only run third-party programs on our output and run in the
# normal build: FreeCadImport.* (not even built there) and freecad_plugin_* (freecadcmd), gltf_node_check (the
# Khronos validator under node), clang_format, and the views (Cli.ReconstructWithViews...;
# RenderViews.* is not even built there): nearly all their time is Mesa's software OpenGL
# and the X server, not instrumented, and Mesa's own allocations would be leaks to
# LeakSanitizer. BuildSolid.AFoldedSurfaceInterferes...: 8 s of OCCT's BOPAlgo_CheckerSI on a
# small sphere. The sample body's STEP/IGES read-backs (SampleBody.Step*, SampleBody.Iges*) too: nearly all of their time is OCCT's own writers
# and readers, which are not instrumented; the builder itself runs under the sanitizers in
# the test-surface cases (BuildSolid.*, WriteStep.*, WriteIges.*). OCCT and FreeCAD are
# not built with the sanitizers; tests/sanitizers/lsan.supp silences leaks whose frames
# are OCCT's only.
#
# The whole-body tests below (LONG_TESTS) run here only with SANITIZER_LONG=1
# (tools/run-long-tests.sh): the sample body tessellated at 0.1 mm and sampled for its
# chordal error, converted to every format through the CLI, batches of a dozen
# conversions. Instrumented, each took one to six minutes in a run on a busy machine; their
# code runs in the quick level on the test surfaces and smaller scans
# (Tessellate*, WriteStep.*, Gltf*, Cli.*, BatchCli.* otherwise), and in full in the
# Release suite. Two CLI tests are long only here, as the quick level's fuzz targets run
# their code under the same sanitizers: Cli.NanAndInfinity... (40 runs of the CLI with bad
# option values: fuzz_option_value) and Cli.NonUtf8FileNames... (fuzz_names); 29 s of the
# level's CPU.
#
#   SANITIZER_LONG=1                         run LONG_TESTS too
#   SANITIZER_TESTS_EXCLUDE=regex            replaces the default exclusion
#   JUNIT=FILE                               ctest's JUnit report (tools/test_summary.py)
set -euo pipefail
cd "$(dirname "$0")/.."
source tools/sanitizer-build.sh
THIRD_PARTY='^FreeCadImport\.|^freecad_plugin_|^gltf_node_check$|^clang_format$|^SampleBody\.(Step|Iges)|^Cli\.ReconstructWithViews|^BuildSolid\.AFoldedSurfaceInterferes'
LONG_TESTS='^SampleBody\.|^GltfSampleBody\.|^gltf_sample_write$|^Cli\.(NanAndInfinityAreUsageErrorsForEveryFloatOption|NonUtf8FileNamesAreEscapedInEveryJsonOutput|AnOutputFailingLateLeavesEveryPreviousOutputAsItWas|ATooFineToleranceFailsEarlyAndSaysWhatFits|ReconstructWritesAPartOfTheBodyMovedByATransform|ReconstructWritesEveryOutputInOneRun|IgesFailingInItsWriterProcessIsTheCommandsErrorAndLeavesNothing|OutputInAnUnwritableDirectoryIsAnOutputErrorAndLeavesNothing)$|^BatchCli\.(JobsOneAndTwoGiveIdenticalFiguresAndGeometry|TwelveScansBadOnesKilledWorkerAndKilledBatchResume|ShardsThroughGnuParallelMergeToTheUnshardedSummary|ProgressOnATerminalQuietInLogs)$'
# And the variations on a scanned body (placements, heights, noise, turns: 5-17 s each
# instrumented, the simulator's ray casting most of it); one of each family stays in the
# quick level (Bodies/TruthBody.LandmarksMatch..., Reconstruct.DefaultScanOfTheBundledBody,
# Clean.NeutralBodyAtDefaultsStageByStage, the CleanVariants).
LONG_TESTS+='|^Segment\.(OneAndTwoMetresTall|ThroughTheCleanStage|ContinuousHeightsAreBinned|BodyOffTheScannerAxis|SliceThicknessIsTheScannersSpacing)$'
LONG_TESTS+='|^Bodies/TruthBody\.(RotationsAboutTheVertical|NoiseThreeMillimetres|MissingBandAtTheFront)|^SegmentFails\.(OnlyTheLegs|BodyLyingDown)$|^Clean\.TallBodiesInABoothForTheirHeight$'
LONG_TESTS+='|^Reconstruct\.(TallBodiesInABoothForTheirHeight|ThinSlicesOfADenseScan|TurnedAboutTheVertical|NoiseFreeAndThreeMillimetreNoise|TwoPercentOutliers|OffTheScannerAxis|ScaledBodiesInOtherUnits)$'
# The density steps (issue 13): three reconstructions of a dense scan (1.5 mm, 96 LEDs), 40 s
# instrumented since the fit stage (its quadrics over up to 100k points). The wall filter's
# sparse sides and the fragments' joins run in the depth-camera tests of the quick level
# (Reconstruct.ScanMissingTheBack..., DepthCameraCaptures...), the fit in every reconstruction.
LONG_TESTS+='|^Reconstruct\.DensityTenTimesHigherInOneRegionThanElsewhere$'
# Five batches of the sample's scans to test what a resume keys on (27 s instrumented since
# the untangle stage); a resume's reruns and completeness checks run in the quick level in
# BatchCli.AGltfWithoutItsBin..., the results' scan keys in test_batch.
LONG_TESTS+='|^BatchCli\.ResumeKeysOnTheScanNotOnTimesOrOrder$'
# The sample body reconstructed and tessellated for an STL that outgrows a file-size limit,
# as Cli.AnOutputFailingLate...; the other FailedRun tests stop before the surface.
LONG_TESTS+='|^FailedRun\.AFailedExportWritesTheWholeReportWithTheError$'
# The scanner-like meshes (issue 13): each reconstructs ~250k surface samples, 1-4 minutes
# instrumented. The sampler runs in the quick level in SurfaceSample.* and SurfaceEdges.*,
# the readers' faces in the io tests, a mesh input in MeshInput.WithoutItsFaces...
LONG_TESTS+='|^ScannerMeshes/ScannerMesh\.|^MeshInput\.(DecimatedNeutralBodyOfTenThousandVertices|StlObjAndPlyOfOneMeshGiveTheSameSurface|AnOpenMeshIsCleanedAClosedOneIsNot)$|^Cli\.ReconstructOfAMeshSamplesItsSurfaceAndSaysSo$'
# Dense scans and a second variation of a family (10-15 s each instrumented; the clean clone
# of 7831d66 took 893 s, 7 s under CI's 15 minutes): the thighs 10 mm apart turned
# (Reconstruct.ThighsTwelveMillimetresApart... stays), a depth capture without the room
# (Reconstruct.DepthCameraCapturesAllAround... and ScanMissingTheBack... stay), the 0.6M-point
# scan of Clean.DenseScanMeetsTheTolerances and Segment.StrayPointsOfADenseScan... (the
# clean and segment steps run on every scan of the quick level).
LONG_TESTS+='|^Reconstruct\.(ThighsTenMillimetresApartTurnedAreSplitUpToTheCrotch|ADepthCaptureWithoutTheRoomIsTurnedTheWayItStands)$'
LONG_TESTS+='|^Clean\.DenseScanMeetsTheTolerances$|^Segment\.StrayPointsOfADenseScanDoNotJoinTheThighs$'
if [ "${SANITIZER_LONG:-0}" = 1 ]; then
  EXCLUDE=${SANITIZER_TESTS_EXCLUDE:-$THIRD_PARTY}
else
  EXCLUDE=${SANITIZER_TESTS_EXCLUDE:-$THIRD_PARTY|$LONG_TESTS}
fi

configure_sanitizer_build
cmake --build "$BUILD_DIR" -j"$(nproc)"
ctest --test-dir "$BUILD_DIR" -E "$EXCLUDE" --output-on-failure -j"$(nproc)" --timeout 1500 \
  ${JUNIT:+--output-junit "$(realpath -m "$JUNIT")"}
