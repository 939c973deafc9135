#include "dartcatch/drivers/camera/timestamp_mapper.hpp"

#include <algorithm>
#include <cmath>

namespace dartcatch::camera {

TimestampMapper::TimestampMapper(const TriggerTimeline* timeline, double max_drift_ppm)
    : timeline_(timeline), max_drift_(std::max(max_drift_ppm, 0.0) * 1e-6) {}

// Frames the upper bound gets to settle (the smallest transfer time of a few frames) before a
// trigger is picked by it: the first frames after a start are often the slowest.
constexpr int kSettleFrames = 32;

void TimestampMapper::reset() {
  have_upper_ = have_lower_ = false;
  frames_seen_ = 0;
  have_frame_id_ = false;
  last_latency_ns_ = 0;
}

std::int64_t TimestampMapper::relax(std::int64_t camera_ns) const {
  const std::int64_t elapsed = camera_ns > last_camera_ns_ ? camera_ns - last_camera_ns_ : 0;
  return static_cast<std::int64_t>(std::ceil(static_cast<double>(elapsed) * max_drift_));
}

MappedFrame TimestampMapper::map(std::int64_t camera_ns, std::int64_t arrival_ns, std::uint64_t frame_id) {
  const std::int64_t slack = relax(camera_ns);
  // A camera clock that jumped back (restart) or ran away invalidates what was learnt.
  if (have_upper_ && camera_ns + 1'000'000'000 < last_camera_ns_) reset();

  const std::int64_t up_sample = arrival_ns - camera_ns;
  upper_ = have_upper_ ? std::min(up_sample, upper_ + slack) : up_sample;
  have_upper_ = true;
  if (have_lower_) lower_ -= slack;
  if (have_lower_ && lower_ > upper_) have_lower_ = false;  // contradiction: a wrong sequence was taken

  MappedFrame out;
  if (timeline_ != nullptr) {
    const std::int64_t period = std::max<std::int64_t>(timeline_->period_ns(), 1);
    // With the tight bound the estimate sits µs after the trigger: allow a quarter period of
    // error either way. With only the upper bound the estimate is late by up to the transfer
    // time, so the trigger is the last one before it.
    const std::int64_t seq = have_lower_ ? timeline_->sequence_at_or_before(camera_ns + lower_ + period / 4)
                                         : timeline_->sequence_at_or_before(camera_ns + upper_);
    out.trigger_sequence = std::max<std::int64_t>(seq, 0);
    out.trigger_ns = timeline_->trigger_ns(out.trigger_sequence);
    const std::int64_t low_sample = out.trigger_ns - camera_ns;
    if (frames_seen_ >= kSettleFrames && low_sample <= upper_) {
      lower_ = have_lower_ ? std::max(lower_, low_sample) : low_sample;
      have_lower_ = true;
    }
    out.exposure_start_ns = camera_ns + (have_lower_ ? lower_ : upper_);
    out.certain = have_lower_;
  } else {
    out.exposure_start_ns = camera_ns + upper_;
    // GigE Vision block ids are 16 bit and skip 0: 65535 is followed by 1.
    std::int64_t step = 1;
    if (have_frame_id_) {
      const std::int64_t d = static_cast<std::int64_t>(frame_id) - static_cast<std::int64_t>(last_frame_id_);
      step = d > 0 ? d : d + 65535;
    }
    out.trigger_sequence = last_sequence_ + step;
    out.trigger_ns = out.exposure_start_ns;
    last_frame_id_ = frame_id;
    have_frame_id_ = true;
  }
  ++frames_seen_;
  last_camera_ns_ = camera_ns;
  last_latency_ns_ = arrival_ns - out.exposure_start_ns;
  last_sequence_ = out.trigger_sequence;
  return out;
}

MappedFrame TimestampMapper::map_synchronised(std::int64_t camera_ns, std::int64_t host_offset_ns,
                                              std::int64_t arrival_ns) {
  MappedFrame out;
  out.exposure_start_ns = camera_ns + host_offset_ns;
  if (timeline_ != nullptr) {
    // Exposure starts µs after the trigger; a quarter period of slack either way covers the
    // synchronisation error and the camera's trigger delay.
    const std::int64_t period = std::max<std::int64_t>(timeline_->period_ns(), 1);
    out.trigger_sequence = std::max<std::int64_t>(timeline_->sequence_at_or_before(out.exposure_start_ns + period / 4), 0);
    out.trigger_ns = timeline_->trigger_ns(out.trigger_sequence);
  } else {
    out.trigger_sequence = last_sequence_ + 1;
    out.trigger_ns = out.exposure_start_ns;
  }
  lower_ = upper_ = host_offset_ns;
  have_lower_ = have_upper_ = true;
  last_camera_ns_ = camera_ns;
  last_latency_ns_ = arrival_ns - out.exposure_start_ns;
  last_sequence_ = out.trigger_sequence;
  return out;
}

MappedFrame TimestampMapper::map_by_arrival(std::int64_t arrival_ns) {
  MappedFrame out;
  out.exposure_start_ns = arrival_ns - last_latency_ns_;
  if (timeline_ != nullptr) {
    out.trigger_sequence = std::max<std::int64_t>(timeline_->sequence_at_or_before(out.exposure_start_ns), 0);
    out.trigger_ns = timeline_->trigger_ns(out.trigger_sequence);
    out.certain = false;  // placed by arrival time only
  } else {
    out.trigger_sequence = last_sequence_ + 1;
    out.trigger_ns = out.exposure_start_ns;
    have_frame_id_ = false;  // the next frame id cannot be diffed against this one
  }
  last_sequence_ = out.trigger_sequence;
  return out;
}

}  // namespace dartcatch::camera
