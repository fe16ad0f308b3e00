#include "datasets-synthetic/synthetic_dataset.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <opencv2/imgcodecs.hpp>

#include "model/dataset.h"
#include "model/file_io.h"
#include "tests/datasets-synthetic/test_configs.h"

namespace omma {
namespace {

std::string FreshFolder(const std::string& name) {
  const std::string path = ::testing::TempDir() + "/omma_" + name;
  std::filesystem::remove_all(path);
  return path;
}

std::string Write(const SyntheticDataset& d, const std::string& folder) {
  AtomicDirectory out(folder, "dataset", false, {});
  WriteSyntheticDataset(out, d);
  return folder;
}

TEST(SyntheticDatasetTest, FolderRoundTripsWithItsTruth) {
  const SyntheticDataset simulated = SimulateDataset(testing::SmallConfig());
  const std::string folder = Write(simulated, FreshFolder("round_trip"));

  const Dataset read = ReadDataset(folder);
  EXPECT_EQ(read.manifest.eyes, 19);
  EXPECT_EQ(read.manifest.pairs, 42);
  EXPECT_EQ(read.manifest.exposures,
            static_cast<int>(simulated.plan.exposures.size()));
  EXPECT_EQ(read.observations.size(), simulated.simulated.observations.size());
  EXPECT_EQ(read.manifest.seed, simulated.config.seed);
  for (size_t i = 0; i < read.observations.size(); i += 101) {
    EXPECT_NEAR(
        (read.observations[i].pixel - simulated.simulated.observations[i].pixel)
            .norm(),
        0.0, 1e-6);
  }

  const SyntheticTruth truth = ReadTruth(read.TruthPath());
  EXPECT_EQ(CameraUnitToJson(truth.unit),
            CameraUnitToJson(simulated.truth.unit));
  ASSERT_EQ(truth.exposures.size(), simulated.truth.exposures.size());
  EXPECT_EQ(ComparePoses(truth.exposures[3].rig_from_board,
                         simulated.truth.exposures[3].rig_from_board)
                .translation_mm,
            0.0);

  const nlohmann::json manifest = ReadJsonFile(folder + "/manifest.json");
  for (const char* key : {"eyes", "pairs", "exposures", "observations",
                          "min_qualifying_exposures_per_eye", "seed"}) {
    EXPECT_TRUE(manifest.contains(key)) << key;
  }
}

TEST(SyntheticDatasetTest, SameSeedGivesByteIdenticalFiles) {
  const SyntheticConfig config = testing::SmallConfig();
  const std::string a = Write(SimulateDataset(config), FreshFolder("a"));
  const std::string b = Write(SimulateDataset(config), FreshFolder("b"));
  for (const char* file : {"manifest.json", "board.json", "truth.json",
                           "observations.csv", "coverage.csv"}) {
    EXPECT_EQ(ReadFileToString(a + "/" + file),
              ReadFileToString(b + "/" + file))
        << file;
  }
}

TEST(SyntheticDatasetTest, AFailedRunLeavesNoFolder) {
  const std::string folder = FreshFolder("failed");
  {
    AtomicDirectory out(folder, "dataset", false, {});
    WriteJsonFile(out.FilePath("manifest.json"), {{"partial", true}});
    // Destroyed without Commit(), as when an exception unwinds.
  }
  EXPECT_FALSE(std::filesystem::exists(folder));
  for (const auto& entry :
       std::filesystem::directory_iterator(::testing::TempDir())) {
    EXPECT_EQ(entry.path().string().find("omma_failed.tmp"), std::string::npos);
  }
}

TEST(SyntheticDatasetTest, AnObservationOfAnUnknownEyeIsNamed) {
  const SyntheticDataset simulated = SimulateDataset(testing::SmallConfig());
  const std::string folder = Write(simulated, FreshFolder("bad_eye"));
  std::vector<Observation> observations = simulated.simulated.observations;
  // The last row stays last when sorted: line = rows + 1 (the header).
  observations.back().eye = 99;
  WriteObservations(folder + "/observations.csv", observations);
  try {
    ReadDataset(folder);
    FAIL() << "read a dataset with eye 99";
  } catch (const FormatError& e) {
    const std::string what = e.what();
    const std::string line =
        "observations.csv: line " + std::to_string(observations.size() + 1);
    EXPECT_NE(what.find(line), std::string::npos) << what;
    EXPECT_NE(what.find("eye 99"), std::string::npos) << what;
  }
}

// --render: the first exposure's raw image, the flat field and the true
// corners are written, listed in the manifest and read back.
TEST(SyntheticDatasetTest, RenderedImagesAreListedInTheManifest) {
  const SyntheticDataset simulated = SimulateDataset(testing::SmallConfig());
  const std::string folder = FreshFolder("rendered");
  ImageRendering rendering;
  rendering.enabled = true;
  rendering.max_exposures = 1;
  {
    AtomicDirectory out(folder, "dataset", false, {});
    WriteSyntheticDataset(out, simulated, rendering);
  }
  const Dataset read = ReadDataset(folder);
  const DatasetImages& images = read.manifest.images;
  ASSERT_EQ(images.exposures.size(), 1u);
  EXPECT_EQ(images.exposures[0].exposure, 0);
  const cv::Mat raw =
      cv::imread(read.FilePath(images.exposures[0].file), cv::IMREAD_UNCHANGED);
  EXPECT_EQ(raw.cols, simulated.config.sensor.width_px);
  EXPECT_EQ(raw.rows, simulated.config.sensor.height_px);
  EXPECT_EQ(raw.type(), CV_8UC1);  // the render default
  EXPECT_FALSE(
      cv::imread(read.FilePath(images.flat_field), cv::IMREAD_UNCHANGED)
          .empty());
  const std::vector<Observation> visible =
      ReadObservations(read.FilePath(images.corners_truth));
  const std::vector<Observation> decodable =
      ReadObservations(read.FilePath(images.corners_decodable));
  EXPECT_GT(decodable.size(), 100u);
  EXPECT_GE(visible.size(), decodable.size());
  for (const Observation& o : visible) EXPECT_EQ(o.exposure, 0);
  // The truth's corners are those the corner simulator observes, without
  // its noise (the small config has no outliers, dropouts or bias).
  size_t simulated_in_exposure_0 = 0;
  for (const Observation& o : simulated.simulated.observations) {
    simulated_in_exposure_0 += o.exposure == 0;
  }
  EXPECT_GE(visible.size(), simulated_in_exposure_0);

  std::filesystem::remove(read.FilePath(images.flat_field));
  EXPECT_THROW(ReadDataset(folder), FormatError);
}

}  // namespace
}  // namespace omma
