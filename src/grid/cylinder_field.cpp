#include "grid/cylinder_field.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>
#include <utility>

// How CylinderField works (the contracts are in cylinder_field.h). Grid stage, paper
// section 3.3: one body segment as a deformed cylinder.
//
// Slices and capsule coordinates. The segment's points are cut into slices across the
// tube's axis (horizontal: `up` is Z for every segment but an arm held out sideways, a
// T-pose, whose axis runs from the hand to the armpit). Each slice gets a frame (a centre
// on the medial axis and a core segment of half-length h across the axis, along the body's
// left-right axis e, or its front-back axis f where the section is longer that way (feet,
// hands); h = 0 for round sections) and every point gets capsule coordinates (sigma, r):
// sigma in [0, 1) runs once around the core counter-clockwise seen from above, r is the
// distance from the core. For h = 0 these are the paper's local cylindrical coordinates
// (sigma = theta / 2 pi); h > 0 keeps wide sections (shoulders with the upper arms)
// single-valued in sigma where a polar ray would graze them. Then, as in the paper:
// theta-sector binning, the median radius per sector, gaps (occlusions) filled by linear
// interpolation around the slice and between slices ("data complement"), and mean-filter
// smoothing.
//
// Filling (FieldOptions::fill_chords). Sectors without points then take the radius where
// their ray meets the straight chord between the sectors with points either side, in the
// slice's plane, rather than the radii interpolated along sigma: a gap cut by a plane (a
// held-out arm's) fills along the plane.
//
// Columns (column_sigmas). Even steps of sigma (arc length of the capsule) on round
// sections; on elongated ones (a foot: heel to toe two or three times its width) `share`
// of the columns are placed by the outline's turning instead, so that the toes' round
// front, where the outline turns fastest, gets the columns an even spacing spends on the
// nearly straight sides.
//
// Rows (row_heights). Spaced along the surface rather than in z: where the outline changes
// fast with height (the top of the foot, under the chin, the top of the head) rows come
// closer together, so that patches are about as long as they are wide and follow the
// profile.

namespace bodyskin {

namespace {

constexpr double kPi = std::numbers::pi;
// A slice needs this many points, and this share of its sectors filled, to give a
// frame and radii of its own; sparser slices are interpolated from their neighbours.
constexpr std::size_t kMinSlicePoints = 8;
constexpr double kMinFilledShare = 0.25;
// Sector count from the data: points per sector in a typical slice, and the fewest.
constexpr double kPointsPerSector = 0.6;
// A slice's extents (its frame) leave out this share of its points at each end, so that
// the outliers a dense scan keeps (a share of its points) do not widen them: none in a
// slice of fewer than 200 points (every slice of the default scan), 25 of 5,000 at
// 0.1 mm slices; on a round section it moves an extent by 0.05 % of the radius.
constexpr double kExtentTrimShare = 0.005;
// A sector holding fewer points than this share of the slice's mean per sector is empty
// (filled from its neighbours like an occluded one): a lone outlier must not set a
// radius where a dense scan saw nothing. At least one point: with the default scan's
// 0.6-5 points per sector every non-empty sector counts, as before.
constexpr double kMinSectorShare = 0.25;
constexpr int kMinSectors = 16;
// Median of |a - b| for two independent N(0, sigma^2) samples, in sigma: 0.6745 sqrt(2).
constexpr double kPairMedianToSigma = 0.9539;
// Range noise (1 sigma, mm) from which the grid is mean-filtered once, and twice: at
// the paper's scanner accuracy (~1-2 mm) the sector medians are smooth enough, and
// filtering them flattens real detail (area -2 % on the shared bodies, measured with
// tools/evaluate_bodies --smooth).
constexpr double kNoiseForOnePass = 1.5;
constexpr double kNoiseForTwoPasses = 3.5;
// Frames are smoothed along the medial axis over this many slices either side.
constexpr int kFrameSmoothing = 3;

// The smallest and largest of v after leaving out `trim` values at each end (v reordered).
std::pair<double, double> trimmed_extent(std::vector<double>& v, std::size_t trim) {
  trim = std::min(trim, (v.size() - 1) / 2);
  const auto lo = v.begin() + static_cast<std::ptrdiff_t>(trim);
  const auto hi = v.end() - 1 - static_cast<std::ptrdiff_t>(trim);
  std::nth_element(v.begin(), lo, v.end());
  const double a = *lo;
  std::nth_element(lo, hi, v.end());
  return {a, *hi};
}

double wrap01(double s) {
  s -= std::floor(s);
  return s >= 1.0 ? 0.0 : s;
}

// The core runs along e when h > 0 and along f when h < 0 (a section longer front to
// back than side to side: the feet, the hands); both agree with polar coordinates at
// h = 0, so h may change sign from slice to slice.
struct Capsule {
  double h, rho;  // h signed, see above; rho > 0
  double perimeter() const { return 4.0 * std::abs(h) + 2.0 * kPi * rho; }
};

void to_capsule_e(const Capsule& c, double lambda, double mu, double* sigma, double* r);
void from_capsule_e(const Capsule& c, double sigma, double* lo, double* mo, double* de, double* df);

// (lambda, mu): the point relative to the slice centre along e and f.
void to_capsule(const Capsule& c, double lambda, double mu, double* sigma, double* r) {
  if (c.h >= 0) return to_capsule_e(c, lambda, mu, sigma, r);
  // Frame turned a quarter: e' = f, f' = -e; sigma' = sigma - 1/4.
  to_capsule_e({-c.h, c.rho}, mu, -lambda, sigma, r);
  *sigma = wrap01(*sigma + 0.25);
}

void from_capsule(const Capsule& c, double sigma, double* lo, double* mo, double* de, double* df) {
  if (c.h >= 0) return from_capsule_e(c, sigma, lo, mo, de, df);
  double l2, m2, d2, f2;
  from_capsule_e({-c.h, c.rho}, sigma - 0.25, &l2, &m2, &d2, &f2);
  *lo = -m2, *mo = l2, *de = -f2, *df = d2;
}

void to_capsule_e(const Capsule& c, double lambda, double mu, double* sigma, double* r) {
  const double P = c.perimeter();
  double s;
  if (std::abs(lambda) <= c.h) {
    if (mu >= 0) {
      s = kPi * c.rho / 2 + (c.h - lambda);
      *r = mu;
    } else {
      s = kPi * c.rho / 2 + 2 * c.h + kPi * c.rho + (lambda + c.h);
      *r = -mu;
    }
  } else if (lambda > c.h) {
    const double phi = std::atan2(mu, lambda - c.h);  // (-pi/2, pi/2)
    s = phi >= 0 ? c.rho * phi : P + c.rho * phi;
    *r = std::hypot(lambda - c.h, mu);
  } else {
    double phi = std::atan2(mu, lambda + c.h);  // (pi/2, pi] or (-pi, -pi/2)
    if (phi < 0) phi += 2 * kPi;
    s = kPi * c.rho / 2 + 2 * c.h + c.rho * (phi - kPi / 2);
    *r = std::hypot(lambda + c.h, mu);
  }
  *sigma = wrap01(s / P);
}

// The ray of sigma: origin (lambda, mu) on the core and unit direction (de, df).
void from_capsule_e(const Capsule& c, double sigma, double* lo, double* mo, double* de,
                    double* df) {
  const double s = wrap01(sigma) * c.perimeter();
  const double q = kPi * c.rho / 2;
  if (s < q) {
    const double phi = s / c.rho;
    *lo = c.h, *mo = 0, *de = std::cos(phi), *df = std::sin(phi);
  } else if (s < q + 2 * c.h) {
    *lo = c.h - (s - q), *mo = 0, *de = 0, *df = 1;
  } else if (s < 3 * q + 2 * c.h) {
    const double phi = kPi / 2 + (s - q - 2 * c.h) / c.rho;
    *lo = -c.h, *mo = 0, *de = std::cos(phi), *df = std::sin(phi);
  } else if (s < 3 * q + 4 * c.h) {
    *lo = -c.h + (s - 3 * q - 2 * c.h), *mo = 0, *de = 0, *df = -1;
  } else {
    const double phi = -kPi / 2 + (s - 3 * q - 4 * c.h) / c.rho;
    *lo = c.h, *mo = 0, *de = std::cos(phi), *df = std::sin(phi);
  }
}

}  // namespace

// The state the steps of CylinderField::build share: the field being made, the segment's
// points per slice, and what the sector medians leave for the gap filling and the noise.
struct CylinderField::Builder {
  Builder(CylinderField& field, const FieldOptions& opts, const char* segment)
      : f(field), options(opts), name(segment) {}

  CylinderField& f;
  const FieldOptions& options;
  const char* name;
  int n = 0;  // slices
  // Points per slice, in (lambda, mu) of the slice plane (origin at 0 for now).
  std::vector<std::vector<Eigen::Vector2d>> slice;
  std::vector<double> deviations;  // |r_a - r_b| of pairs of a sector's radii, all slices
  std::vector<bool> row_ok;        // per slice: enough sectors filled
  std::size_t filled = 0;          // sectors with data, all slices

  void set_axes(const FieldAxes& axes);
  void slice_points(const std::vector<Eigen::Vector3d>& points, double z0, double z1);
  void choose_sectors();
  Status make_frames();
  void sector_radii();
  int sector_medians(int k, std::vector<std::vector<double>>& bins);
  void fill_around_slice(int k);
  Status fill_between_slices();
  void estimate_noise();
  void smooth();
};

void CylinderField::Builder::set_axes(const FieldAxes& axes) {
  const Eigen::Vector3d up = axes.up.normalized();
  if (up != Eigen::Vector3d::UnitZ()) {
    // The tube's x along e across the axis, y = up x e, z = up.
    const Eigen::Vector3d x = (axes.e - axes.e.dot(up) * up).normalized();
    f.rotated_ = true;
    f.to_local_.row(0) = x.transpose();
    f.to_local_.row(1) = up.cross(x).transpose();
    f.to_local_.row(2) = up.transpose();
    f.e_ = Eigen::Vector2d(1, 0);
  } else {
    f.e_ = Eigen::Vector2d(axes.e.x(), axes.e.y()).normalized();
  }
  f.f_ = Eigen::Vector2d(-f.e_.y(), f.e_.x());  // z x e
}

void CylinderField::Builder::slice_points(const std::vector<Eigen::Vector3d>& points, double z0,
                                          double z1) {
  slice.assign(static_cast<std::size_t>(n), {});
  std::vector<double> zsum(n, 0.0);
  for (const auto& body_point : points) {
    const Eigen::Vector3d p = f.to_local(body_point);
    if (p.z() < z0 || p.z() > z1) continue;
    const int k = std::min(n - 1, static_cast<int>((p.z() - z0) / f.step_));
    slice[k].push_back(Eigen::Vector2d(p.x(), p.y()));
    zsum[k] += p.z();
  }
  // Each slice stands at the mean height of its points (a body-line scanner's slice
  // is one height; the bin's middle may be half a slice off it), or at the bin's
  // middle when empty. Bins are disjoint, so the heights increase.
  f.slice_z_.resize(n);
  for (int k = 0; k < n; ++k) {
    f.slice_z_[k] = slice[k].empty() ? z0 + (k + 0.5) * f.step_
                                     : zsum[k] / static_cast<double>(slice[k].size());
  }
}

// Sectors: as many as the data fill (a typical slice has 0.6 points per sector or
// more; gaps are filled), at most options.sectors: a thin arm of a small body gets fewer.
void CylinderField::Builder::choose_sectors() {
  std::vector<std::size_t> counts;
  for (const auto& sl : slice) {
    if (!sl.empty()) counts.push_back(sl.size());
  }
  std::size_t typical = 0;
  if (!counts.empty()) {
    std::nth_element(counts.begin(),
                     counts.begin() + static_cast<std::ptrdiff_t>(counts.size() / 2), counts.end());
    typical = counts[counts.size() / 2];
  }
  int k = static_cast<int>(static_cast<double>(typical) / kPointsPerSector);
  k = std::clamp(k, kMinSectors, std::max(kMinSectors, options.sectors));
  f.sectors_ = k + (k & 1);
}

// Frames: centre of the extents along e and f (robust to one-sided sampling),
// core half-length from the difference of the extents.
Status CylinderField::Builder::make_frames() {
  std::vector<Frame> raw(n);
  std::vector<bool> has(n, false);
  std::vector<double> ea, fa;
  int with_data = 0;
  for (int k = 0; k < n; ++k) {
    if (slice[k].size() < kMinSlicePoints) continue;
    ea.clear(), fa.clear();
    for (const auto& q : slice[k]) ea.push_back(q.dot(f.e_)), fa.push_back(q.dot(f.f_));
    const auto trim =
        static_cast<std::size_t>(kExtentTrimShare * static_cast<double>(slice[k].size()));
    const auto [emin, emax] = trimmed_extent(ea, trim);
    const auto [fmin, fmax] = trimmed_extent(fa, trim);
    const double ce = 0.5 * (emin + emax), cf = 0.5 * (fmin + fmax);
    raw[k].centre = ce * f.e_ + cf * f.f_;
    const double we = 0.5 * (emax - emin), wf = 0.5 * (fmax - fmin);
    raw[k].half_length = we - wf;  // signed: see Capsule
    raw[k].ref_radius = std::max(1.0, std::min(we, wf));
    has[k] = true;
    ++with_data;
  }
  if (with_data < 3) {
    return reconstruct_error(std::string("grid: the ") + name + " has too few points to model (" +
                             std::to_string(with_data) + " slices with data)");
  }
  // Fill frames of empty slices from the nearest slices with data, then smooth.
  for (int k = 0; k < n; ++k) {
    if (has[k]) continue;
    int a = k - 1, b = k + 1;
    while (a >= 0 && !has[a]) --a;
    while (b < n && !has[b]) ++b;
    if (a < 0)
      raw[k] = raw[b];
    else if (b >= n)
      raw[k] = raw[a];
    else {
      const double t = double(k - a) / double(b - a);
      raw[k].centre = (1 - t) * raw[a].centre + t * raw[b].centre;
      raw[k].half_length = (1 - t) * raw[a].half_length + t * raw[b].half_length;
      raw[k].ref_radius = (1 - t) * raw[a].ref_radius + t * raw[b].ref_radius;
    }
  }
  f.frames_.resize(n);
  for (int k = 0; k < n; ++k) {
    Frame acc{Eigen::Vector2d::Zero(), 0, 0};
    int cnt = 0;
    for (int d = -kFrameSmoothing; d <= kFrameSmoothing; ++d) {
      const int j = std::clamp(k + d, 0, n - 1);
      acc.centre += raw[j].centre;
      acc.half_length += raw[j].half_length;
      acc.ref_radius += raw[j].ref_radius;
      ++cnt;
    }
    f.frames_[k] = {acc.centre / cnt, acc.half_length / cnt, acc.ref_radius / cnt};
  }
  return ok_status();
}

// Median radius per sector; the spread about it estimates the range noise.
void CylinderField::Builder::sector_radii() {
  const int K = f.sectors_;
  f.radius_.assign(static_cast<std::size_t>(n) * K, -1.0);
  std::vector<std::vector<double>> bins(K);
  row_ok.assign(static_cast<std::size_t>(n), false);
  for (int k = 0; k < n; ++k) {
    const int nf = sector_medians(k, bins);
    filled += static_cast<std::size_t>(nf);
    if (nf >= kMinFilledShare * K) {
      row_ok[k] = true;
      fill_around_slice(k);
    }
  }
  f.filled_fraction_ = static_cast<double>(filled) / (static_cast<double>(n) * K);
}

// Slice k's points binned by sigma, and the median radius of every sector holding enough of
// them; the sectors filled.
int CylinderField::Builder::sector_medians(int k, std::vector<std::vector<double>>& bins) {
  const int K = f.sectors_;
  for (auto& b : bins) b.clear();
  const Frame& fr = f.frames_[k];
  const Capsule cap{fr.half_length, fr.ref_radius};
  for (const auto& q : slice[k]) {
    const Eigen::Vector2d d = q - fr.centre;
    double sigma, r;
    to_capsule(cap, d.dot(f.e_), d.dot(f.f_), &sigma, &r);
    bins[std::min(K - 1, static_cast<int>(sigma * K))].push_back(r);
  }
  const auto min_count = std::max<std::size_t>(
      1, static_cast<std::size_t>(kMinSectorShare * static_cast<double>(slice[k].size()) / K));
  int nf = 0;
  for (int s = 0; s < K; ++s) {
    auto& b = bins[s];
    if (b.size() < min_count) continue;
    // Independent pairs of the sector's radii, in the order the points came (before
    // nth_element reorders them): |r_a - r_b| of two normal samples has median
    // 0.954 sigma whatever the sector's size, where a deviation from the sector's own
    // median would be biased low for the few points a sector holds.
    for (std::size_t i = 0; i + 1 < b.size(); i += 2)
      deviations.push_back(std::abs(b[i] - b[i + 1]));
    auto mid = b.begin() + static_cast<std::ptrdiff_t>(b.size() / 2);
    std::nth_element(b.begin(), mid, b.end());
    // For an even count the mean of the two middle radii: taking the upper one alone
    // biased every sector of 2 or 4 points outwards.
    double median = *mid;
    if (b.size() % 2 == 0) median = 0.5 * (median + *std::max_element(b.begin(), mid));
    f.radius_[static_cast<std::size_t>(k) * K + s] = median;

    ++nf;
  }
  return nf;
}

// Around the slice: linear interpolation across empty sectors, or along the
// straight chord between the sectors either side (options.fill_chords).
void CylinderField::Builder::fill_around_slice(int k) {
  const int K = f.sectors_;
  const Frame& fr = f.frames_[k];
  const Capsule cap{fr.half_length, fr.ref_radius};
  double* row = &f.radius_[static_cast<std::size_t>(k) * K];
  std::vector<double> copy(row, row + K);
  const auto ray = [&](int s) {  // the sector's middle: origin and direction
    double lo, mo, de, df;
    from_capsule(cap, (s + 0.5) / K, &lo, &mo, &de, &df);
    return std::pair{Eigen::Vector2d(lo, mo), Eigen::Vector2d(de, df)};
  };
  const auto point = [&](int s, double r) {
    const auto [o, d] = ray(s);
    return Eigen::Vector2d(o + r * d);
  };
  for (int s = 0; s < K; ++s) {
    if (copy[s] >= 0) continue;
    int da = 1, db = 1;
    while (copy[((s - da) % K + K) % K] < 0) ++da;
    while (copy[(s + db) % K] < 0) ++db;
    const int sa = ((s - da) % K + K) % K, sb = (s + db) % K;
    const double ra = copy[sa], rb = copy[sb];
    row[s] = ra + (rb - ra) * da / double(da + db);
    if (!options.fill_chords) continue;
    // The sector's ray o + r d meets the chord pa + t (pb - pa): solve for (r, t).
    const Eigen::Vector2d pa = point(sa, ra), pb = point(sb, rb);
    const auto [o, d] = ray(s);
    Eigen::Matrix2d m;
    m << d.x(), pa.x() - pb.x(), d.y(), pa.y() - pb.y();
    if (std::abs(m.determinant()) < 1e-9) continue;
    const Eigen::Vector2d rt = m.inverse() * (pa - o);
    if (rt.x() > 0 && rt.y() >= 0 && rt.y() <= 1) row[s] = rt.x();
  }
}

// Between slices: rows without enough data from the nearest good rows.
Status CylinderField::Builder::fill_between_slices() {
  const int K = f.sectors_;
  int ok_rows = 0;
  for (bool b : row_ok) ok_rows += b;
  if (ok_rows < 2) {
    return reconstruct_error(
        std::string("grid: the ") + name +
        " is too sparse to model (no two slices cover a quarter of its outline)");
  }
  for (int k = 0; k < n; ++k) {
    if (row_ok[k]) continue;
    int a = k - 1, b = k + 1;
    while (a >= 0 && !row_ok[a]) --a;
    while (b < n && !row_ok[b]) ++b;
    for (int s = 0; s < K; ++s) {
      double v;
      if (a < 0)
        v = f.radius_[static_cast<std::size_t>(b) * K + s];
      else if (b >= n)
        v = f.radius_[static_cast<std::size_t>(a) * K + s];
      else {
        const double t = double(k - a) / double(b - a);
        v = (1 - t) * f.radius_[static_cast<std::size_t>(a) * K + s] +
            t * f.radius_[static_cast<std::size_t>(b) * K + s];
      }
      f.radius_[static_cast<std::size_t>(k) * K + s] = v;
    }
  }
  return ok_status();
}

// The range noise (1 sigma) from the pairs' deviations, and the passes of the mean filter
// (smooth) it asks for.
void CylinderField::Builder::estimate_noise() {
  if (!deviations.empty()) {
    auto mid = deviations.begin() + static_cast<std::ptrdiff_t>(deviations.size() / 2);
    std::nth_element(deviations.begin(), mid, deviations.end());
    f.noise_mm_ = *mid / kPairMedianToSigma;
  }
  f.smooth_passes_ = options.smooth_passes >= 0         ? options.smooth_passes
                     : f.noise_mm_ < kNoiseForOnePass   ? 0
                     : f.noise_mm_ < kNoiseForTwoPasses ? 1
                                                        : 2;
}

// Mean filter, 3 x 3 over (slice, sector), sectors wrapping, slices clamped; by
// default as many passes as the noise asks for (the paper: "window size selected as
// appropriate for each segment").
void CylinderField::Builder::smooth() {
  const int K = f.sectors_;
  std::vector<double> tmp(f.radius_.size());
  for (int pass = 0; pass < f.smooth_passes_; ++pass) {
    for (int k = 0; k < n; ++k) {
      for (int s = 0; s < K; ++s) {
        double acc = 0;
        for (int dk = -1; dk <= 1; ++dk) {
          const int kk = std::clamp(k + dk, 0, n - 1);
          for (int ds = -1; ds <= 1; ++ds)
            acc += f.radius_[static_cast<std::size_t>(kk) * K + (s + ds + K) % K];
        }
        tmp[static_cast<std::size_t>(k) * K + s] = acc / 9.0;
      }
    }
    f.radius_.swap(tmp);
  }
}

// The steps in order (the head of this file): slices and their heights, the sector count, the
// frames, sector medians with the gaps around each slice filled, slices without enough data
// from their neighbours ("data complement"), the noise, the smoothing.
Result<CylinderField> CylinderField::build(const std::vector<Eigen::Vector3d>& points, double z0,
                                           double z1, const FieldAxes& axes,
                                           const FieldOptions& options, const char* name) {
  // A tube without points comes with z0 = +huge (the lowest of none): no slice to make.
  if (!(z1 > z0) || !std::isfinite(z1 - z0)) {
    return reconstruct_error(std::string("grid: the ") + name +
                             " has too few points to model (no slice with data)");
  }
  CylinderField f;
  f.z0_ = z0;
  f.z1_ = z1;
  f.step_ = options.slice_mm;
  f.sectors_ = options.sectors;
  Builder b(f, options, name);
  b.set_axes(axes);
  b.n = std::max(1, static_cast<int>(std::ceil((z1 - z0) / f.step_)));
  b.slice_points(points, z0, z1);
  b.choose_sectors();
  BODYSKIN_RETURN_IF_ERROR(b.make_frames());
  b.sector_radii();
  BODYSKIN_RETURN_IF_ERROR(b.fill_between_slices());
  b.estimate_noise();
  b.smooth();
  return f;
}

void CylinderField::slice_position(double z, int* a, int* b, double* t) const {
  const int n = static_cast<int>(slice_z_.size());
  const auto it = std::upper_bound(slice_z_.begin(), slice_z_.end(), z);
  if (it == slice_z_.begin()) {
    *a = *b = 0, *t = 0;
  } else if (it == slice_z_.end()) {
    *a = *b = n - 1, *t = 0;
  } else {
    *b = static_cast<int>(it - slice_z_.begin());
    *a = *b - 1;
    *t = (z - slice_z_[*a]) / (slice_z_[*b] - slice_z_[*a]);
  }
}

CylinderField::Frame CylinderField::frame_at(double z) const {
  int a, b;
  double t;
  slice_position(z, &a, &b, &t);
  return {(1 - t) * frames_[a].centre + t * frames_[b].centre,
          (1 - t) * frames_[a].half_length + t * frames_[b].half_length,
          (1 - t) * frames_[a].ref_radius + t * frames_[b].ref_radius};
}

double CylinderField::radius_at(double sigma, double z) const {
  const int K = sectors_;
  int a, b;
  double t;
  slice_position(z, &a, &b, &t);
  const double y = wrap01(sigma) * K - 0.5;
  const double yf = std::floor(y);
  const int s0 = ((static_cast<int>(yf) % K) + K) % K, s1 = (s0 + 1) % K;
  const double u = y - yf;
  const auto R = [&](int k, int s) { return radius_[static_cast<std::size_t>(k) * K + s]; };
  return (1 - t) * ((1 - u) * R(a, s0) + u * R(a, s1)) + t * ((1 - u) * R(b, s0) + u * R(b, s1));
}

Eigen::Vector3d CylinderField::eval(double sigma, double z) const {
  return to_body(eval_local(sigma, z));
}

Eigen::Vector3d CylinderField::eval_local(double sigma, double z) const {
  const double zc = std::clamp(z, z0_, z1_);
  const Frame fr = frame_at(zc);
  double lo, mo, de, df;
  from_capsule({fr.half_length, fr.ref_radius}, sigma, &lo, &mo, &de, &df);
  const double r = radius_at(sigma, zc);
  const Eigen::Vector2d xy = fr.centre + (lo + r * de) * e_ + (mo + r * df) * f_;
  return {xy.x(), xy.y(), z};
}

double CylinderField::sigma_of(const Eigen::Vector3d& body_point) const {
  const Eigen::Vector3d p = to_local(body_point);
  const Frame fr = frame_at(std::clamp(p.z(), z0_, z1_));
  const Eigen::Vector2d d = Eigen::Vector2d(p.x(), p.y()) - fr.centre;
  double sigma, r;
  to_capsule({fr.half_length, fr.ref_radius}, d.dot(e_), d.dot(f_), &sigma, &r);
  return sigma;
}

Eigen::Vector3d CylinderField::centre(double z) const {
  const Frame fr = frame_at(std::clamp(z, z0_, z1_));
  return to_body({fr.centre.x(), fr.centre.y(), z});
}

std::vector<double> CylinderField::column_sigmas(double z, int cols, double sigma0,
                                                 double share) const {
  std::vector<double> out(cols);
  for (int j = 0; j < cols; ++j) out[j] = sigma0 + double(j) / cols;
  // Elongation |h| / (|h| + rho) of the section: 0 round, about 0.6 on a foot; the
  // turning share grows from nothing at kRound to all of `share` at kElongated.
  constexpr double kRound = 0.2, kElongated = 0.4;
  const Frame fr = frame_at(std::clamp(z, z0_, z1_));
  const double elong = std::abs(fr.half_length) / (std::abs(fr.half_length) + fr.ref_radius);
  const double x = std::clamp((elong - kRound) / (kElongated - kRound), 0.0, 1.0);
  const double lambda = share * x * x * (3 - 2 * x);
  if (lambda <= 0 || cols < 3) return out;
  // The outline at M points, smoothed (sector medians are noisy, and the linear fill
  // between them puts kinks where the data are sparse).
  const int M = 16 * cols;
  std::vector<Eigen::Vector2d> q(M), tmp(M);
  for (int i = 0; i < M; ++i) q[i] = eval_local(sigma0 + double(i) / M, z).head<2>();
  constexpr int kSmoothingPasses = 16;  // a binomial kernel of about +-3 samples (1 sigma)
  for (int pass = 0; pass < kSmoothingPasses; ++pass) {
    for (int i = 0; i < M; ++i) tmp[i] = 0.25 * (q[(i + M - 1) % M] + q[(i + 1) % M]) + 0.5 * q[i];
    q.swap(tmp);
  }
  // Weight of the sample interval i -> i + 1: (1 - lambda) of its share of the length
  // plus lambda of its share of the turning (half the angle at each of its ends).
  const auto angle = [](const Eigen::Vector2d& u, const Eigen::Vector2d& v) {
    return std::abs(std::atan2(u.x() * v.y() - u.y() * v.x(), u.dot(v)));
  };
  std::vector<double> len(M), turn(M);
  double total_len = 0, total_turn = 0;
  for (int i = 0; i < M; ++i) {
    const Eigen::Vector2d &a = q[(i + M - 1) % M], &b = q[i], &c = q[(i + 1) % M],
                          &d = q[(i + 2) % M];
    len[i] = (c - b).norm();
    turn[i] = 0.5 * (angle(b - a, c - b) + angle(c - b, d - c));
    total_len += len[i];
    total_turn += turn[i];
  }
  if (total_len <= 0 || total_turn <= 0) return out;
  std::vector<double> cum(M + 1, 0.0);
  for (int i = 0; i < M; ++i) {
    cum[i + 1] = cum[i] + (1 - lambda) * len[i] / total_len + lambda * turn[i] / total_turn;
  }
  // Column j where the cumulative weight reaches j / cols (the first stays at sigma0).
  int i = 0;
  for (int j = 1; j < cols; ++j) {
    const double target = cum[M] * j / cols;
    while (i < M - 1 && cum[i + 1] < target) ++i;
    const double w = cum[i + 1] - cum[i];
    out[j] = sigma0 + (i + (w > 0 ? (target - cum[i]) / w : 0.0)) / M;
  }
  return out;
}

double CylinderField::perimeter(double z) const {
  constexpr int kSamples = 64;
  double len = 0;
  Eigen::Vector3d prev = eval(0, z);
  for (int i = 1; i <= kSamples; ++i) {
    const Eigen::Vector3d p = eval(double(i) / kSamples, z);
    len += (p - prev).norm();
    prev = p;
  }
  return len;
}

std::vector<double> CylinderField::row_heights(double z0, double z1, double spacing,
                                               int min_rows) const {
  // Profile length between z0 and z1: per slice interval, the longest path any column
  // of the grid takes: dz, the largest change of radius and the medial axis' shift.
  const int K = sectors_;
  constexpr int kSamples = 400;
  std::vector<double> zs(kSamples + 1), len(kSamples + 1, 0.0);
  for (int i = 0; i <= kSamples; ++i) zs[i] = z0 + (z1 - z0) * i / kSamples;
  for (int i = 1; i <= kSamples; ++i) {
    const double za = zs[i - 1], zb = zs[i];
    double dr = 0;
    for (int s = 0; s < K; ++s) {
      const double sigma = (s + 0.5) / K;
      dr = std::max(dr, std::abs(radius_at(sigma, zb) - radius_at(sigma, za)));
    }
    const double dc = (frame_at(zb).centre - frame_at(za).centre).norm();
    len[i] = len[i - 1] + std::sqrt((zb - za) * (zb - za) + dr * dr + dc * dc);
  }
  const int rows = std::max(min_rows, static_cast<int>(std::lround(len.back() / spacing)));
  std::vector<double> out(rows + 1);
  int j = 1;
  for (int r = 0; r <= rows; ++r) {
    const double target = len.back() * r / rows;
    while (j < kSamples && len[j] < target) ++j;
    const double seg = len[j] - len[j - 1];
    const double t = seg > 0 ? (target - len[j - 1]) / seg : 0.0;
    out[r] = zs[j - 1] + t * (zs[j] - zs[j - 1]);
  }
  out.front() = z0;
  out.back() = z1;
  return out;
}

}  // namespace bodyskin
