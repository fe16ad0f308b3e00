#include "detect/image_set_detection.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <opencv2/core.hpp>

#include "model/statistics.h"

namespace omma {

int ImageSetDetection::Skipped() const {
  return static_cast<int>(std::count_if(
      images.begin(), images.end(),
      [](const ImageDetectionReport& r) { return !r.skipped.empty(); }));
}

double ImageSetDetection::Seconds() const {
  double seconds = 0.0;
  for (const ImageDetectionReport& r : images) seconds += r.seconds;
  return seconds;
}

namespace {

// Reads, corrects and detects one image into `detection`; throws for an
// image that cannot be used.
void DetectOne(const ImageToDetect& image, const ShellLayout& layout,
               const Board& board, const RawDetectionOptions& options,
               const FlatDarkCorrection& correction,
               ImageDetectionReport* report, ImageSetDetection* detection) {
  const cv::Mat raw = correction.Apply(ReadRawImage(image.path), image.path);
  const RawImageDetection found =
      DetectRawImage(raw, image.exposure, layout, board, options, image.path);
  report->discs = found.DiscsFound();
  report->corners = static_cast<int>(found.observations.size());
  for (const EyeDetection& eye : found.eyes) {
    detection->eye_corners[eye.eye - 1] += eye.corners;
  }
  detection->observations.insert(detection->observations.end(),
                                 found.observations.begin(),
                                 found.observations.end());
}

}  // namespace

ImageSetDetection DetectImageSet(const std::vector<ImageToDetect>& images,
                                 const ShellLayout& layout, const Board& board,
                                 const RawDetectionOptions& options,
                                 const FlatDarkCorrection& correction,
                                 const ImageDetectionProgress& progress) {
  options.Check();
  ImageSetDetection detection;
  detection.eye_corners.assign(layout.EyeCount(), 0);
  // One detection per thread: OpenCV's own threads would only compete.
  const int opencv_threads = cv::getNumThreads();
  cv::setNumThreads(1);
  for (const ImageToDetect& image : images) {
    ImageDetectionReport report;
    report.exposure = image.exposure;
    report.file = image.name;
    const auto start = std::chrono::steady_clock::now();
    try {
      DetectOne(image, layout, board, options, correction, &report, &detection);
    } catch (const std::invalid_argument&) {
      cv::setNumThreads(opencv_threads);
      throw;  // bad options, not a bad image
    } catch (const std::exception& e) {
      report.skipped = e.what();
    }
    report.seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start)
            .count();
    detection.images.push_back(report);
    if (progress) {
      progress(report, static_cast<int>(detection.images.size()),
               static_cast<int>(images.size()));
    }
  }
  cv::setNumThreads(opencv_threads);
  std::sort(detection.observations.begin(), detection.observations.end(),
            ObservationLess);
  return detection;
}

std::vector<ImageToDetect> ImagesOfFolder(const std::string& folder) {
  std::vector<ImageToDetect> images;
  for (const std::string& path : ListImageFiles(folder)) {
    ImageToDetect image;
    image.exposure = static_cast<int>(images.size());
    image.path = path;
    image.name = std::filesystem::path(path).filename().string();
    images.push_back(image);
  }
  return images;
}

nlohmann::json DetectionReportToJson(const std::string& source,
                                     const ImageSetDetection& detection) {
  nlohmann::json list = nlohmann::json::array();
  for (const ImageDetectionReport& r : detection.images) {
    nlohmann::json row = {{"exposure", r.exposure},
                          {"file", r.file},
                          {"discs_found", r.discs},
                          {"corners", r.corners},
                          {"seconds", r.seconds}};
    if (!r.skipped.empty()) row["skipped"] = r.skipped;
    list.push_back(row);
  }
  nlohmann::json eyes = nlohmann::json::array();
  for (size_t i = 0; i < detection.eye_corners.size(); ++i) {
    eyes.push_back({{"eye", i + 1}, {"corners", detection.eye_corners[i]}});
  }
  return {{"format", "omma.detection"},
          {"version", 1},
          {"source", source},
          {"images_used", detection.Used()},
          {"images_skipped", detection.Skipped()},
          {"images", list},
          {"eyes", eyes}};
}

std::string DetectionSummary(const ImageSetDetection& detection) {
  const std::vector<int>& corners = detection.eye_corners;
  const auto [fewest, most] =
      std::minmax_element(corners.begin(), corners.end());
  const size_t n = detection.images.size();
  char line[256];
  std::snprintf(
      line, sizeof(line),
      "%zu images (%d skipped), %zu corners; per eye min %d, median "
      "%d, max %d; %.2f s per image",
      n, detection.Skipped(), detection.observations.size(),
      corners.empty() ? 0 : *fewest,
      static_cast<int>(
          UpperMedian(std::vector<double>(corners.begin(), corners.end()))),
      corners.empty() ? 0 : *most,
      detection.Seconds() / static_cast<double>(std::max<size_t>(1, n)));
  return line;
}

}  // namespace omma
