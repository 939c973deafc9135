#include "sim/dart_raster.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <optional>

#include "sim/colour.hpp"
#include "sim/pose.hpp"

namespace dartcatch::sim::detail {

namespace {

// A convex quad in the image with a flat colour, optionally shaded across (cylinders: one
// side catches the light).
struct Primitive {
  Eigen::Vector2d corner[4];
  Rgb colour;
  double shade_plus = 1.0;   // at edge corner0 -> corner1
  double shade_minus = 1.0;  // at edge corner2 -> corner3
  double depth = 0.0;        // distance from the camera, for painter's order
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;  // inclusive pixel bounds
};

// Projection restricted to the well-behaved part of the distortion polynomial: far off-axis
// points could fold back into the image.
std::optional<Eigen::Vector2d> safe_project(const CameraModel& camera, const Eigen::Vector3d& p) {
  const Eigen::Vector3d c = camera.to_camera(p);
  if (c.z() < 0.05) return std::nullopt;
  const Eigen::Vector2d n(c.x() / c.z(), c.y() / c.z());
  if (n.squaredNorm() > 1.0) return std::nullopt;
  return camera.distort_to_pixel(n);
}

bool finish(Primitive& p, const Eigen::Vector3d (&world)[4], const CameraModel& camera) {
  for (int i = 0; i < 4; ++i) {
    const auto px = safe_project(camera, world[i]);
    if (!px) return false;
    p.corner[i] = *px;
  }
  double lo_x = 1e300, lo_y = 1e300, hi_x = -1e300, hi_y = -1e300;
  for (const auto& c : p.corner) {
    lo_x = std::min(lo_x, c.x());
    lo_y = std::min(lo_y, c.y());
    hi_x = std::max(hi_x, c.x());
    hi_y = std::max(hi_y, c.y());
  }
  p.x0 = static_cast<int>(std::floor(lo_x));
  p.y0 = static_cast<int>(std::floor(lo_y));
  p.x1 = static_cast<int>(std::ceil(hi_x));
  p.y1 = static_cast<int>(std::ceil(hi_y));
  p.depth = ((world[0] + world[2]) * 0.5 - camera.centre()).norm();
  return true;
}

// A cylinder (or cone, with different end radii) seen from the camera: its silhouette is the
// quad between the end points offset perpendicular to both the axis and the viewing ray.
void add_cylinder(std::vector<Primitive>& out, const CameraModel& camera, const Eigen::Vector3d& a,
                  const Eigen::Vector3d& b, double radius_a, double radius_b, const Rgb& colour,
                  double shade_plus, double shade_minus) {
  const Eigen::Vector3d axis = (b - a).normalized();
  const Eigen::Vector3d view = (0.5 * (a + b) - camera.centre()).normalized();
  Eigen::Vector3d side = axis.cross(view);
  if (side.norm() < 1e-9) side = axis.unitOrthogonal();
  side.normalize();
  const Eigen::Vector3d world[4] = {a + radius_a * side, b + radius_b * side, b - radius_b * side,
                                    a - radius_a * side};
  Primitive p;
  p.colour = colour;
  p.shade_plus = shade_plus;
  p.shade_minus = shade_minus;
  if (finish(p, world, camera)) out.push_back(p);
}

void add_dart(std::vector<Primitive>& out, const CameraModel& camera, const DartGeometry& g,
              const DartPose& pose) {
  const Eigen::Vector3d tip = pose.tip(g);
  auto along = [&](double from_tip) -> Eigen::Vector3d { return tip - from_tip * pose.axis; };
  const double barrel_start = g.tip_length;
  const double shaft_start = barrel_start + g.barrel_length;
  const double flight_start = shaft_start + g.shaft_length;
  const double flight_end = flight_start + g.flight_length;

  add_cylinder(out, camera, along(0.0), along(barrel_start), 0.0004, 0.0012, {190.0, 190.0, 195.0},
               1.15, 0.8);
  add_cylinder(out, camera, along(barrel_start), along(shaft_start), g.barrel_radius, g.barrel_radius,
               {135.0, 135.0, 140.0}, 1.4, 0.55);
  add_cylinder(out, camera, along(shaft_start), along(flight_start), g.shaft_radius, g.shaft_radius,
               {26.0, 26.0, 28.0}, 1.2, 0.8);

  const Eigen::Vector3d light = Eigen::Vector3d(0.3, 0.8, 0.5).normalized();
  const Eigen::Vector3d side = pose.axis.cross(pose.up);
  for (int k = 0; k < 4; ++k) {
    const double angle = k * 0.5 * 3.14159265358979323846;
    const Eigen::Vector3d radial = std::cos(angle) * pose.up + std::sin(angle) * side;
    const Eigen::Vector3d normal = pose.axis.cross(radial);
    const double lambert = 0.7 + 0.3 * std::abs(normal.dot(light));
    const Eigen::Vector3d world[4] = {along(flight_start), along(flight_end),
                                      along(flight_end) + g.flight_span * radial,
                                      along(flight_start) + g.flight_span * radial};
    Primitive p;
    p.colour = {kDartBlue.r * lambert, kDartBlue.g * lambert, kDartBlue.b * lambert};
    if (finish(p, world, camera)) out.push_back(p);
  }
}

struct Flight {
  const Throw* t;
  double start_ns, end_ns;  // the part of the exposure the dart is in the air
};

int time_samples_for(const CameraModel& camera, const DartGeometry& g, const Flight& f,
                     const DartRasterSettings& settings) {
  const DartPose a = pose_since_release(*f.t, seconds_since_release(*f.t, f.start_ns));
  const DartPose b = pose_since_release(*f.t, seconds_since_release(*f.t, f.end_ns));
  double motion = 0.0;
  bool any = false;
  for (const auto& [pa, pb] : {std::pair{a.tip(g), b.tip(g)}, std::pair{a.tail(g), b.tail(g)}}) {
    const auto qa = safe_project(camera, pa), qb = safe_project(camera, pb);
    if (qa && qb) {
      motion = std::max(motion, (*qa - *qb).norm());
      any = true;
    }
  }
  if (!any) return settings.max_time_samples;
  const int n = static_cast<int>(std::ceil(motion / settings.max_step_px));
  return std::clamp(n, 1, settings.max_time_samples);
}

void draw(const Primitive& p, const SensorRect& r, int supersampling, std::vector<float>& layer) {
  double area = 0.0;
  for (int i = 0; i < 4; ++i) {
    const auto& c0 = p.corner[i];
    const auto& c1 = p.corner[(i + 1) % 4];
    area += c0.x() * c1.y() - c1.x() * c0.y();
  }
  if (std::abs(area) < 1e-9) return;  // seen edge-on
  const double orientation = area > 0.0 ? 1.0 : -1.0;
  // Edge functions, normalised to pixel distances, positive inside.
  double ea[4], eb[4], ec[4];
  for (int i = 0; i < 4; ++i) {
    const auto& c0 = p.corner[i];
    const auto& c1 = p.corner[(i + 1) % 4];
    const Eigen::Vector2d d = c1 - c0;
    const double length = std::max(d.norm(), 1e-12);
    ea[i] = -d.y() * orientation / length;
    eb[i] = d.x() * orientation / length;
    ec[i] = -(ea[i] * c0.x() + eb[i] * c0.y());
  }
  const int x0 = std::max(p.x0, r.x), x1 = std::min(p.x1, r.x + r.width - 1);
  const int y0 = std::max(p.y0, r.y), y1 = std::min(p.y1, r.y + r.height - 1);
  const double step = 1.0 / supersampling;
  const double first = 0.5 * step - 0.5;
  const double per_sample = 1.0 / (supersampling * supersampling);
  const bool shaded = p.shade_plus != p.shade_minus;
  for (int y = y0; y <= y1; ++y) {
    for (int x = x0; x <= x1; ++x) {
      int covered = 0;
      double shade_sum = 0.0;
      for (int sy = 0; sy < supersampling; ++sy) {
        const double py = y + first + sy * step;
        for (int sx = 0; sx < supersampling; ++sx) {
          const double px = x + first + sx * step;
          double e[4];
          bool inside = true;
          for (int i = 0; i < 4; ++i) {
            e[i] = ea[i] * px + eb[i] * py + ec[i];
            inside = inside && e[i] >= 0.0;
          }
          if (!inside) continue;
          ++covered;
          if (shaded) {
            const double across = e[0] / std::max(e[0] + e[2], 1e-12);
            shade_sum += p.shade_plus + (p.shade_minus - p.shade_plus) * across;
          } else {
            shade_sum += 1.0;
          }
        }
      }
      if (covered == 0) continue;
      const double coverage = covered * per_sample;
      const double shade = shade_sum * per_sample;  // already weighted by coverage
      float* px = layer.data() + 4 * (static_cast<std::size_t>(y - r.y) * r.width + (x - r.x));
      const auto keep = static_cast<float>(1.0 - coverage);
      px[0] = px[0] * keep + static_cast<float>(std::min(255.0, p.colour.r * shade / coverage) * coverage);
      px[1] = px[1] * keep + static_cast<float>(std::min(255.0, p.colour.g * shade / coverage) * coverage);
      px[2] = px[2] * keep + static_cast<float>(std::min(255.0, p.colour.b * shade / coverage) * coverage);
      px[3] = px[3] * keep + static_cast<float>(coverage);
    }
  }
}

}  // namespace

DartLayer rasterise_darts(const CameraModel& camera, const DartGeometry& geometry,
                          const std::vector<Throw>& throws, std::int64_t t0_ns,
                          std::int64_t exposure_ns, const SensorRect& window,
                          const DartRasterSettings& settings) {
  DartLayer layer;
  const double t0 = static_cast<double>(t0_ns);
  const double t1 = static_cast<double>(t0_ns + exposure_ns);
  std::vector<Flight> flights;
  for (const Throw& t : throws) {
    const double start = std::max(t0, static_cast<double>(t.release_ns));
    const double end = std::min(t1, static_cast<double>(t.impact_ns));
    if (start < end) flights.push_back({&t, start, end});
  }
  if (flights.empty() || window.empty()) return layer;

  int samples = 1;
  for (const Flight& f : flights)
    samples = std::max(samples, time_samples_for(camera, geometry, f, settings));

  // Time samples at the centres of equal slices of the exposure.
  std::vector<std::vector<Primitive>> per_sample(static_cast<std::size_t>(samples));
  int lo_x = window.x + window.width, lo_y = window.y + window.height, hi_x = window.x - 1,
      hi_y = window.y - 1;
  for (int i = 0; i < samples; ++i) {
    const double t = t0 + (i + 0.5) * (t1 - t0) / samples;
    for (const Flight& f : flights) {
      if (t < static_cast<double>(f.t->release_ns)) continue;
      const DartPose pose = pose_since_release(*f.t, seconds_since_release(*f.t, t));
      if (pose.tip(geometry).z() <= 0.0) continue;  // stuck in the board: drawn no more
      add_dart(per_sample[i], camera, geometry, pose);
    }
    auto& prims = per_sample[i];
    std::stable_sort(prims.begin(), prims.end(),
                     [](const Primitive& a, const Primitive& b) { return a.depth > b.depth; });
    for (const Primitive& p : prims) {
      lo_x = std::min(lo_x, p.x0);
      lo_y = std::min(lo_y, p.y0);
      hi_x = std::max(hi_x, p.x1);
      hi_y = std::max(hi_y, p.y1);
    }
  }
  lo_x = std::max(lo_x, window.x);
  lo_y = std::max(lo_y, window.y);
  hi_x = std::min(hi_x, window.x + window.width - 1);
  hi_y = std::min(hi_y, window.y + window.height - 1);
  if (hi_x < lo_x || hi_y < lo_y) return layer;
  layer.rect = {lo_x, lo_y, hi_x - lo_x + 1, hi_y - lo_y + 1};
  const std::size_t size = 4 * static_cast<std::size_t>(layer.rect.width) * layer.rect.height;
  layer.rgba.assign(size, 0.0f);
  std::vector<float> sample_layer(size, 0.0f);
  const auto weight = static_cast<float>(1.0 / samples);
  for (const auto& prims : per_sample) {
    if (prims.empty()) continue;
    std::fill(sample_layer.begin(), sample_layer.end(), 0.0f);
    for (const Primitive& p : prims) draw(p, layer.rect, settings.supersampling, sample_layer);
    for (std::size_t k = 0; k < size; ++k) layer.rgba[k] += weight * sample_layer[k];
  }
  return layer;
}

}  // namespace dartcatch::sim::detail
