// dartcatch cameras: the cameras Aravis finds, with model, serial, address and whether each has
// the features the pipeline needs (docs/cameras.md, "dartcatch cameras").
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "cli_args.hpp"
#include "dartcatch/drivers/aravis/camera_survey.hpp"
#include "dartcatch/drivers/aravis/fake_gige_camera.hpp"
#include "dartcatch/drivers/aravis/private_network.hpp"
#include "dartcatch/drivers/sim/renderer.hpp"
#include "dartcatch/drivers/sim/trigger_clock.hpp"
#include "dartcatch/rt/runtime/clock.hpp"
#include "dartcatch/tools/commands.hpp"
#include "dartcatch/tools/run_config.hpp"

namespace dartcatch::tools {

namespace {

// The two simulated GigE cameras of `cameras: aravis-fake`, for trying the command without
// hardware.
struct FakePair {
  sim::SceneConfig scene = SimCellConfig::default_live_scene();
  sim::DartGeometry geometry;
  std::vector<CameraCalibration> rig;
  std::vector<sim::Throw> throws;
  std::unique_ptr<sim::Renderer> renderer;
  std::unique_ptr<sim::TriggerClock> clock;
  std::vector<std::unique_ptr<aravis::FakeGigeCamera>> cameras;

  Result<void> start() {
    if (auto net = aravis::enter_private_network({"127.0.0.2"}); !net) return net;
    scene.throws = 1;
    rig = sim::default_rig(scene);
    throws = sim::generate_throws(scene, geometry);
    renderer = std::make_unique<sim::Renderer>(scene, geometry, rig, throws);
    clock = std::make_unique<sim::TriggerClock>(scene, rt::monotonic_ns());
    const char* addresses[2] = {"127.0.0.1", "127.0.0.2"};
    for (int i = 0; i < 2; ++i) {
      aravis::FakeGigeConfig f;
      f.address = addresses[i];
      f.serial = "DC" + std::to_string(i);
      f.camera = i;
      cameras.push_back(std::make_unique<aravis::FakeGigeCamera>(*renderer, throws, *clock, scene, f));
      if (auto started = cameras.back()->start(); !started) return started;
    }
    return {};
  }
};

void print(const aravis::CameraSurvey& s) {
  std::printf("%s\n  vendor %s, model %s, serial %s, address %s, %s\n", s.id.c_str(), s.vendor.c_str(), s.model.c_str(),
              s.serial.c_str(), s.address.c_str(), s.protocol.c_str());
  if (!s.opened) {
    std::printf("  cannot be opened: %s\n", s.open_error.c_str());
    return;
  }
  for (const aravis::FeatureCheck& f : s.features) {
    const char* mark = f.present ? "ok     " : (f.required ? "MISSING" : "absent ");
    std::printf("  %s %-40s %s%s\n", mark, f.feature.c_str(), f.required ? "" : "(optional) ", f.detail.c_str());
  }
  std::printf("  %s\n", s.usable() ? "usable by dartcatch run (cameras: aravis)"
                                   : "NOT usable: a required feature is missing (docs/cameras.md)");
}

}  // namespace

int run_cameras(Args args) {
  std::string only;
  bool fake = false;
  ArgParser parser("dartcatch cameras",
                   "Lists the GigE Vision and USB3 Vision cameras Aravis finds: model, serial, address, and\n"
                   "whether each has the features the pipeline needs (docs/cameras.md).");
  parser.option("camera", &only, "only this camera: device id, serial number or IP address (also one discovery misses)");
  parser.flag("fake", &fake,
              "first start the two simulated GigE cameras of `cameras: aravis-fake` (127.0.0.1, 127.0.0.2, in a "
              "private network namespace; needs root)");
  if (const int code = parse_or_exit_code(parser, args); code >= 0) return code;

  FakePair pair;
  if (fake) {
    if (auto started = pair.start(); !started) {
      std::fprintf(stderr, "dartcatch cameras: %s\n", started.error().message.c_str());
      return 1;
    }
  }
  std::vector<aravis::CameraSurvey> found = aravis::survey_cameras(only);
  // Discovery broadcasts; the simulators on loopback may not hear it: ask them by address.
  if (fake && only.empty()) {
    for (const auto& cam : pair.cameras) {
      bool listed = false;
      for (const auto& s : found) listed = listed || s.id == cam->device_id() || s.address == cam->config().address;
      if (!listed) {
        auto direct = aravis::survey_cameras(cam->config().address);
        found.insert(found.end(), direct.begin(), direct.end());
      }
    }
  }
  if (found.empty()) {
    std::printf("no camera found (GigE Vision: same subnet, firewall open for UDP 3956; USB3 Vision: udev rights)\n");
    return 1;
  }
  int usable = 0;
  for (const aravis::CameraSurvey& s : found) {
    print(s);
    usable += s.usable() ? 1 : 0;
  }
  std::printf("%zu camera(s) found, %d usable\n", found.size(), usable);
  return usable > 0 ? 0 : 1;
}

}  // namespace dartcatch::tools
