#include "scene_options.hpp"

#include <string>

namespace dartcatch::tools {

void add_scene_options(ArgParser& parser, sim::SceneConfig& scene) {
  parser.option("throws", &scene.throws, "number of throws");
  parser.option("seed", &scene.seed, "random seed (the scene is deterministic by seed)");
  parser.option("fps", &scene.fps, "trigger rate, frames per second (1..1000)");
  parser.option("wobble", &scene.wobble_max_deg, "maximum wobble amplitude of the dart axis, degrees (0..45)");
  parser.option("cameras", &scene.cameras, "number of cameras (2..4)");
  parser.option("speed-min", &scene.speed_min, "slowest throw, m/s");
  parser.option("speed-max", &scene.speed_max, "fastest throw, m/s");
  parser.option("noise", &scene.noise_sigma, "sensor noise sigma, grey levels");
  parser.option("distractors", &scene.distractors, "dart-coloured blobs in each camera's background");
  parser.option("drop", &scene.drop_probability, "probability that a frame is missing");
  parser.option("drop-camera", &scene.drop_camera, "only this camera's frames go missing (-1: every camera's)");
  parser.option("incomplete", &scene.incomplete_probability, "probability that a frame is incomplete");
}

Result<void> validate_scene(const sim::SceneConfig& s) {
  if (s.throws < 1 || s.throws > 10000) return fail("--throws must be 1..10000, got " + std::to_string(s.throws));
  if (!(s.fps >= 1.0 && s.fps <= 1000.0)) return fail("--fps must be 1..1000, got " + std::to_string(s.fps));
  if (!(s.wobble_max_deg >= 0.0 && s.wobble_max_deg <= 45.0)) return fail("--wobble must be 0..45 degrees");
  if (s.cameras < 2 || s.cameras > 4) return fail("--cameras must be 2..4, got " + std::to_string(s.cameras));
  if (!(s.speed_min > 0.0 && s.speed_min <= s.speed_max && s.speed_max <= 30.0)) {
    return fail("--speed-min/--speed-max must satisfy 0 < min <= max <= 30 m/s");
  }
  if (!(s.noise_sigma >= 0.0 && s.noise_sigma <= 50.0)) return fail("--noise must be 0..50");
  if (s.distractors < 0 || s.distractors > 20) return fail("--distractors must be 0..20");
  if (!(s.drop_probability >= 0.0 && s.drop_probability <= 1.0)) return fail("--drop must be 0..1");
  if (s.drop_camera < -1 || s.drop_camera >= s.cameras) {
    return fail("--drop-camera must be -1 (all) or a camera 0.." + std::to_string(s.cameras - 1) + ", got " +
                std::to_string(s.drop_camera));
  }
  if (!(s.incomplete_probability >= 0.0 && s.incomplete_probability <= 1.0)) return fail("--incomplete must be 0..1");
  return {};
}

}  // namespace dartcatch::tools
