// omma render-scene: a raw compound image of a 3D scene, with its true
// depth per sub-image pixel.
#include <gflags/gflags.h>

#include <cstdio>
#include <string>

#include "cli/command.h"
#include "cli/flags.h"
#include "datasets-synthetic/raw_renderer.h"
#include "datasets-synthetic/scene.h"
#include "datasets-synthetic/scene_renderer.h"
#include "datasets-synthetic/synthetic_dataset.h"
#include "model/file_io.h"

DEFINE_string(scene, "",
              "render-scene: the scene file (\"omma.scene\", docs/formats.md; "
              "the standard scenes are in datasets-synthetic/scenes/).");

namespace omma::cli {
namespace {

int RunRenderScene(const std::vector<std::string>&) {
  RequireFlag("truth", FLAGS_truth);
  RequireFlag("scene", FLAGS_scene);
  RequireFlag("out", FLAGS_out);
  CheckOutputExtension(FLAGS_out, {".png"});
  for (const std::string& file :
       {FLAGS_out, SceneFlatPath(FLAGS_out), SceneDepthPath(FLAGS_out),
        SceneTruthPath(FLAGS_out)}) {
    CheckOutputAgainstInputs(file, {FLAGS_truth, FLAGS_scene});
    CheckOutputFile(file);
  }
  const CameraUnit unit = ReadTrueUnit(FLAGS_truth);
  const Scene scene = ReadScene(FLAGS_scene);
  const SceneRenderer renderer(unit, scene, RenderConfig());
  const uint64_t seed = FLAGS_seed >= 0 ? static_cast<uint64_t>(FLAGS_seed) : 1;
  Progress("rendering \"" + scene.name + "\" through " +
           std::to_string(unit.EyeCount()) + " eyes");
  const RenderedScene rendered =
      renderer.Render(SceneNoiseSeed(seed), FlatFieldNoiseSeed(seed));
  WriteRenderedScene(FLAGS_out, rendered, renderer,
                     {FLAGS_scene, FLAGS_truth, seed});
  std::printf(
      "scene \"%s\": %zu of %d eyes see it\nwritten %s, %s, %s and %s\n",
      scene.name.c_str(), rendered.eyes_seeing_scene.size(), unit.EyeCount(),
      FLAGS_out.c_str(), SceneFlatPath(FLAGS_out).c_str(),
      SceneDepthPath(FLAGS_out).c_str(), SceneTruthPath(FLAGS_out).c_str());
  return 0;
}

}  // namespace

Command RenderSceneCommand() {
  Command command;
  command.name = "render-scene";
  command.summary = "render a 3D scene into a raw compound image, with depth";
  command.usage =
      "omma render-scene --truth truth.json --scene scene.json --out raw.png\n"
      "                  [--seed N]\n\n"
      "Renders the scene (textured planes, boxes, spheres, a ground plane;\n"
      "docs/formats.md) through the true unit with the image model of the\n"
      "other renderers (PSF, vignetting, field stop, photon and read noise,\n"
      "8-bit; docs/simulator.md). Beside raw.png it writes raw.flat.png\n"
      "(the unit's flat field: a uniform white target, for reconstruct\n"
      "--flat), raw.depth.tiff (float32, the sensor's size, raw pixels: the\n"
      "true range in mm from each pixel's eye along the pixel's ray, 0\n"
      "where none) and raw.truth.json. --seed sets the noise (default 1).";
  command.flags = {"truth", "scene", "out", "seed"};
  command.run = RunRenderScene;
  return command;
}

}  // namespace omma::cli
