// dartcatch replay: run the pipeline over a recording and write its hit predictions.
#include <cstdio>
#include <numbers>

#include "cli_args.hpp"
#include "detector_option.hpp"
#include "dartcatch/tools/axis_report.hpp"
#include "dartcatch/tools/commands.hpp"
#include "dartcatch/tools/replay_engine.hpp"
#include "progress.hpp"

namespace dartcatch::tools {

int run_replay(Args args) {
  std::string dir, predictions, detector = "best";
  PipelineConfig config;
  std::string model(rt::measurement_model_name(config.stereo.model));
  ArgParser parser("dartcatch replay", "Runs the detector and tracker over a recording, trigger by trigger, and writes\n"
                                       "t_ns,track,x,y,cov_xx,cov_xy,cov_yy,t_impact_ns,n_meas per hit prediction.");
  parser.positional("DIR", &dir, "recording folder");
  parser.option("predictions", &predictions, "CSV file to write (required)");
  parser.option("model", &model,
                "measurement model: viewline-midpoint (Approach 1), per-camera (Approach 2) or per-camera-com "
                "(Approach 2 tracking the centre of mass with the dart's axis)");
  parser.option("max-gap", &config.stereo.max_gap_m, "viewline gap above which a stereo pair is rejected, m");
  parser.option("accel-noise", &config.stereo.tracker.accel_noise_q, "filter process noise density q, m^2/s^3 (viewline-midpoint model)");
  parser.option("measurement-floor", &config.stereo.tracker.measurement_floor_m,
                "sigma added to every 3D measurement, m (per-camera model: the learnt floor's start)");
  parser.option("floor-adapt-gain", &config.stereo.tracker.floor_adapt_gain,
                "per-camera model: gain of the learnt floor per view (0: fixed floor)");
  parser.option("view-accel-noise", &config.stereo.tracker.view_accel_noise_q,
                "per-camera model: filter process noise density q, m^2/s^3");
  parser.option("view-gate", &config.stereo.tracker.view_gate_chi2,
                "per-camera model: gate on one camera's constraints (chi-square, 2 dof)");
  parser.option("floor-settle", &config.stereo.tracker.floor_settle_steps,
                "per-camera model: measurements before the floor is learnt");
  parser.option("floor-min", &config.stereo.tracker.floor_min_m, "per-camera model: smallest learnt floor, m");
  parser.option("floor-max", &config.stereo.tracker.floor_max_m, "per-camera model: largest learnt floor, m");
  parser.option("tip-wobble-ratio", &config.stereo.tracker.tip_wobble_ratio,
                "per-camera model: the tip's swing per unit of the flight's (adds to the hit covariance)");
  parser.option("swing-start", &config.stereo.tracker.swing_start_measurements,
                "per-camera-swing model: measurements before a trajectory's swing bank takes over");
  parser.option("swing-start-velocity-sigma", &config.stereo.tracker.swing_start_velocity_sigma,
                "per-camera-swing model: velocity sigma (m/s per axis) below which the swing bank may take over");
  parser.option("swing-hypotheses", &config.stereo.tracker.swing_hypotheses,
                "per-camera-swing model: frequency hypotheses per trajectory");
  parser.option("swing-f-min", &config.stereo.tracker.swing_f_min_hz, "per-camera-swing model: lowest swing frequency, Hz");
  parser.option("swing-f-max", &config.stereo.tracker.swing_f_max_hz, "per-camera-swing model: highest swing frequency, Hz");
  parser.option("swing-decay", &config.stereo.tracker.swing_decay, "per-camera-swing model: the swing's decay rate, 1/s");
  parser.option("swing-q", &config.stereo.tracker.swing_q, "per-camera-swing model: the swing's white acceleration noise, m^2/s^3");
  parser.option("swing-sigma", &config.stereo.tracker.swing_sigma_m, "per-camera-swing model: the swing's prior sigma, m");
  parser.option("swing-path-q", &config.stereo.tracker.swing_path_q,
                "per-camera-swing model: the path's white acceleration noise, m^2/s^3");
  parser.option("swing-floor-gain", &config.stereo.tracker.swing_floor_gain,
                "per-camera-swing model: gain of the learnt floor per view (0: fixed at swing-floor)");
  parser.option("swing-floor-min", &config.stereo.tracker.swing_floor_min_m,
                "per-camera-swing model: smallest learnt floor, m");
  parser.option("swing-variance-factor-min", &config.stereo.tracker.swing_variance_factor_min,
                "per-camera-swing model: smallest a-posteriori variance factor of the hit covariance");
  parser.option("swing-variance-factor-max", &config.stereo.tracker.swing_variance_factor_max,
                "per-camera-swing model: largest a-posteriori variance factor of the hit covariance");
  parser.option("swing-variance-prior-dof", &config.stereo.tracker.swing_variance_prior_dof,
                "per-camera-swing model: pseudo degrees of freedom shrinking the variance factor toward 1");
  parser.option("swing-noise-per-power", &config.stereo.tracker.swing_noise_per_power,
                "per-camera-swing model: the swing's noise per unit of its learnt power and omega^3 (0: swing-q)");
  parser.option("swing-power-gain", &config.stereo.tracker.swing_power_gain,
                "per-camera-swing model: gain of the learnt swing power per view");
  parser.option("swing-floor", &config.stereo.tracker.swing_floor_m, "per-camera-swing model: measurement floor, m");
  parser.option("axis-prior", &config.stereo.tracker.axis_prior_rad,
                "per-camera-com model: the axis' starting sigma about the flight direction, rad");
  parser.option("image-axis-sigma-min", &config.stereo.tracker.image_axis_sigma_min_rad,
                "per-camera-com model: smallest sigma of a detection's image axis, rad");
  parser.option("wobble-adapt-gain", &config.stereo.tracker.wobble_adapt_gain,
                "per-camera-com model: gain of the learnt wobble per step");
  std::string axes;
  double axis_prior_deg = 15.0;
  parser.option("axes", &axes,
                "also measure the dart's 3D axis from cameras 0 and 1 against the recording's truth: CSV file to "
                "write, summary printed (docs/estimator.md, section 10)");
  parser.option("axes-prior-deg", &axis_prior_deg, "with --axes: the flight-direction prior's sigma, degrees");
  double truth_axes = 0.0;
  parser.option("truth-axes", &truth_axes,
                "diagnostic: replace each detection's image axis by the true one plus noise of this sigma, rad "
                "(0: off; an ideal orientation sensor, docs/estimator.md section 10)");
  add_detector_option(parser, &detector);
  if (const int code = parse_or_exit_code(parser, args); code >= 0) return code;
  if (!apply_detector_option(detector, "dartcatch replay", config)) return 2;
  if (const auto parsed = rt::parse_measurement_model(model)) {
    config.stereo.model = *parsed;
  } else {
    std::fprintf(stderr, "dartcatch replay: --model must be one of %s; got '%s'\n",
                 std::string(rt::kMeasurementModelChoices).c_str(), model.c_str());
    return 2;
  }
  if (predictions.empty()) {
    std::fprintf(stderr, "dartcatch replay: --predictions FILE is required (see dartcatch replay --help)\n");
    return 2;
  }
  Progress progress("replay: triggers");
  AxisReporter axis_reporter(axis_prior_deg * std::numbers::pi / 180.0);
  ReplayTriggerHook hook;
  if (!axes.empty()) {
    hook = [&axis_reporter](const Recording& rec, const TriggerRow& trigger,
                            std::span<const rt::CameraDetections> cams) { axis_reporter.observe(rec, trigger, cams); };
  }
  TruthAxes truth(truth_axes);
  ReplayCandidateHook rewrite;
  if (truth_axes > 0.0) {
    rewrite = [&truth](const Recording& rec, const TriggerRow& trigger, std::size_t camera,
                       std::vector<rt::Candidate>& candidates) { truth.rewrite(rec, trigger, camera, candidates); };
  }
  auto result = replay_recording(dir, config, std::ref(progress), hook, rewrite);
  if (!result) {
    std::fprintf(stderr, "dartcatch replay: %s\n", result.error().message.c_str());
    return 1;
  }
  if (auto w = write_predictions(predictions, result->predictions); !w) {
    std::fprintf(stderr, "dartcatch replay: %s\n", w.error().message.c_str());
    return 1;
  }
  std::fputs(format_replay_counts(*result).c_str(), stdout);
  if (!axes.empty()) {
    if (auto w = write_axis_samples(axes, axis_reporter.report()); !w) {
      std::fprintf(stderr, "dartcatch replay: %s\n", w.error().message.c_str());
      return 1;
    }
    std::fputs(format_axis_report(axis_reporter.report()).c_str(), stdout);
  }
  return 0;
}

}  // namespace dartcatch::tools
