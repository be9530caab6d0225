// SPDX-License-Identifier: BSD-3-Clause
// TiltSweepAssembler: telegram/tag pairing in a bounded history, per-beam tilt, sweeps closed at turns.
#include <roomscan/io/scanner_model.h>
#include <roomscan/io/tilt_sweep_assembler.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>

namespace roomscan {

namespace {

/** Moves the oldest element of a queue into out; false when the queue is empty. */
template<typename Queue, typename T>
bool
popFront(Queue& queue, T& out)
{
  if (queue.empty())
    return false;
  out = std::move(queue.front());
  queue.pop_front();
  return true;
}

constexpr double kPi = 3.14159265358979323846;
constexpr double kTickRadians = kTiltTickDegrees * kPi / 180.0;

[[noreturn]] void
invalid(const char* field, const std::string& value, const char* range)
{
  throw std::invalid_argument(std::string("roomscan::TiltSweepAssembler::Params::") + field + " = " + value +
                              " is out of range (valid: " + range + ")");
}

PointScan
nanPoint(std::uint16_t beam, std::uint32_t line, float tilt)
{
  PointScan p;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  p.x = p.y = p.z = p.range = nan;
  p.data[3] = 1.0f;
  p.tilt = tilt;
  p.beam = beam;
  p.line = line;
  return p;
}

} // namespace

void
TiltSweepAssembler::Params::validate() const
{
  if (!std::isfinite(mirror_offset) || std::abs(mirror_offset) > 1.0)
    invalid("mirror_offset", std::to_string(mirror_offset), "-1 .. 1 m");
  if (!(mirror_period > 0.0) || !std::isfinite(mirror_period))
    invalid("mirror_period", std::to_string(mirror_period), "> 0 s");
  if (history < 2 || history > 128)
    invalid("history", std::to_string(history), "2 .. 128 measurements");
  if (max_wait < 1 || static_cast<std::size_t>(max_wait) > history)
    invalid("max_wait", std::to_string(max_wait), "1 .. history");
  if (max_interpolation_gap < 1 || max_interpolation_gap > 64)
    invalid("max_interpolation_gap", std::to_string(max_interpolation_gap), "1 .. 64 measurements");
}

TiltSweepAssembler::TiltSweepAssembler() : TiltSweepAssembler(Params{}) {}

TiltSweepAssembler::TiltSweepAssembler(const Params& params)
{
  setParams(params);
}

void
TiltSweepAssembler::setParams(const Params& params)
{
  params.validate();
  params_ = params;
  geometries_.clear();
}

void
TiltSweepAssembler::reset()
{
  const Params p = params_;
  const bool lines = line_output_;
  *this = TiltSweepAssembler(p);
  line_output_ = lines;
}

void
TiltSweepAssembler::setLineOutput(bool enabled)
{
  line_output_ = enabled;
  if (!enabled)
    lines_.clear();
}

bool
TiltSweepAssembler::popLine(AssembledLine& line)
{
  return popFront(lines_, line);
}

bool
TiltSweepAssembler::beamTiming(int n, int j, double period, double& time, double& duration, double& angle_deg)
{
  const std::optional<ScannerModel> model = ScannerModel::lms200ForValueCount(n);
  if (!model || j < 0 || j >= n)
    return false;
  ScannerModel m = *model;
  m.period = period;
  angle_deg = m.beamAngleDeg(j);
  duration = m.measurementDuration();
  time = m.beamTime(j);
  return true;
}

const TiltSweepAssembler::Geometry*
TiltSweepAssembler::geometry(int n)
{
  for (const auto& g : geometries_)
    if (g.n == n)
      return &g;
  Geometry g;
  g.n = n;
  for (int j = 0; j < n; ++j) {
    double t = 0.0, duration = 0.0, a = 0.0;
    if (!beamTiming(n, j, params_.mirror_period, t, duration, a))
      return nullptr;
    g.sin_a.push_back(std::sin(a * kPi / 180.0));
    g.cos_a.push_back(std::cos(a * kPi / 180.0));
    g.fraction.push_back(t / duration);
  }
  geometries_.push_back(std::move(g));
  return &geometries_.back();
}

std::int64_t
TiltSweepAssembler::unwrap(std::uint8_t index)
{
  if (!have_ref_) {
    have_ref_ = true;
    ref_ = index;
    return ref_;
  }
  std::int64_t d = (static_cast<std::int64_t>(index) - ref_) & 0xFF;
  if (d >= 128)
    d -= 256;
  const std::int64_t s = ref_ + d;
  ref_ = std::max(ref_, s);
  return s;
}

void
TiltSweepAssembler::addTelegram(const LmsMeasuredValues& values, std::int64_t timestamp_ns)
{
  ++stats_.telegrams;
  const int n = static_cast<int>(values.size());
  if (!values.has_indices || geometry(n) == nullptr) {
    ++stats_.telegrams_bad;
    return;
  }
  const std::int64_t s = unwrap(values.telegram_index);
  if (have_final_ && s <= last_final_) {
    ++stats_.telegrams_late;
    return;
  }
  auto it =
    std::lower_bound(pending_.begin(), pending_.end(), s, [](const Pending& p, std::int64_t v) { return p.seq < v; });
  if (it != pending_.end() && it->seq == s) {
    ++stats_.telegrams_duplicate;
    return;
  }
  if (have_seen_telegram_ && s > last_seen_telegram_ + 1)
    stats_.telegrams_missing += static_cast<std::uint64_t>(s - last_seen_telegram_ - 1);
  if (!have_seen_telegram_ || s > last_seen_telegram_)
    last_seen_telegram_ = s;
  have_seen_telegram_ = true;
  Pending p;
  p.seq = s;
  p.timestamp_ns = timestamp_ns;
  p.ranges.resize(n);
  for (int j = 0; j < n; ++j)
    p.ranges[j] = static_cast<float>(values.metres(j));
  pending_.insert(it, std::move(p));
  process(false);
}

void
TiltSweepAssembler::addCanMessage(const TiltCanMessage& message)
{
  if (const auto* tag = std::get_if<AngleTag>(&message)) {
    ++stats_.tags;
    if (tag->encoder_fault) {
      ++stats_.tags_fault;
      return;
    }
    const std::int64_t s = unwrap(tag->telegram_index);
    if (have_final_ && s <= last_final_)
      ++stats_.tags_late; // still kept: it can bracket an interpolation
    const Tag t{tag->encoder_ticks, tag->increasing ? 1 : -1};
    auto [it, inserted] = tags_.emplace(s, t);
    if (!inserted) {
      if (it->second.ticks == t.ticks && it->second.direction == t.direction)
        ++stats_.tags_duplicate;
      else
        ++stats_.tags_conflicting;
    }
  } else if (const auto* turn = std::get_if<TurnEvent>(&message)) {
    const std::int64_t b = unwrap(turn->telegram_index) + 1;
    auto it = turns_.find(b);
    if (it != turns_.end() && it->second.real) {
      ++stats_.turns_duplicate;
      return;
    }
    ++stats_.turns;
    const Turn t{true, turn->encoder_ticks, turn->increasing ? 1 : -1};
    if (it != turns_.end()) { // detected earlier from the direction flags; the frame came late
      ++stats_.turns_late;
      if (!have_final_ || b > last_final_)
        it->second = t;
    } else if (have_final_ && b <= last_final_) {
      ++stats_.turns_late; // its measurements are already in a sweep
    } else {
      turns_.emplace(b, t);
    }
  } else if (const auto* status = std::get_if<TiltStatus>(&message)) {
    ++stats_.status_frames;
    // [ticks per 361-value measurement]; rescaled per variant is not needed: LMS200 0.5 deg is 2 rotations.
    status_rate_ticks_ = std::abs(status->speed) * 0.01 * 2.0 * params_.mirror_period / kTiltTickDegrees;
  }
  process(false);
}

void
TiltSweepAssembler::flush()
{
  process(true);
  // A turn after the last telegram still ends its sweep (rows after that telegram stay NaN), as it does when a
  // later telegram is finalized: else losing the few telegrams between the last turn and the end loses a sweep.
  for (auto it = have_frontier_ ? turns_.upper_bound(frontier_) : turns_.begin(); have_final_ && it != turns_.end();
       it = turns_.upper_bound(frontier_)) {
    closeSweep(it->second.real ? SweepEnd::Turn : SweepEnd::LostTurn, it->first - 1);
    frontier_ = it->first;
    have_frontier_ = true;
  }
  if (have_final_)
    closeSweep(SweepEnd::EndOfStream, last_final_);
  prune();
}

bool
TiltSweepAssembler::popSweep(AssembledSweep& sweep)
{
  return popFront(ready_, sweep);
}

bool
TiltSweepAssembler::realAnchor(std::int64_t s, Anchor& anchor) const
{
  const auto t = tags_.find(s);
  if (t != tags_.end()) {
    anchor = {true, true, false, static_cast<double>(t->second.ticks), t->second.direction};
    return true;
  }
  const auto b = turns_.find(s);
  if (b != turns_.end() && b->second.real) {
    anchor = {true, true, false, static_cast<double>(b->second.ticks), b->second.direction};
    return true;
  }
  return false;
}

bool
TiltSweepAssembler::boundaryBetween(std::int64_t lo, std::int64_t hi) const
{
  const auto it = turns_.upper_bound(lo);
  return it != turns_.end() && it->first < hi;
}

TiltSweepAssembler::Anchor
TiltSweepAssembler::interpolate(std::int64_t s) const
{
  Anchor a, b;
  std::int64_t p = s - 1, q = s + 1;
  const int gap = params_.max_interpolation_gap;
  for (; p >= s - gap; --p)
    if (realAnchor(p, a))
      break;
  for (; q <= s + gap; ++q)
    if (realAnchor(q, b))
      break;
  if (!a.known || !b.known || boundaryBetween(p, q))
    return {};
  if (turns_.count(q) == 0 && a.direction != b.direction)
    return {}; // a turn between them whose frame was lost: no guess
  Anchor r;
  r.known = true;
  r.exact = false;
  r.ticks = a.ticks + (b.ticks - a.ticks) * static_cast<double>(s - p) / static_cast<double>(q - p);
  r.direction = a.direction;
  return r;
}

TiltSweepAssembler::Anchor
TiltSweepAssembler::startAnchor(std::int64_t s) const
{
  Anchor a;
  if (realAnchor(s, a))
    return a;
  return interpolate(s);
}

TiltSweepAssembler::Anchor
TiltSweepAssembler::endAnchor(std::int64_t s, const Anchor& start) const
{
  const auto b = turns_.find(s + 1);
  if (b != turns_.end() && b->second.real)
    return {true, true, false, static_cast<double>(b->second.ticks), start.direction};
  const auto t = tags_.find(s + 1);
  if (t != tags_.end())
    return {true, true, false, static_cast<double>(t->second.ticks), start.direction};
  Anchor r = interpolate(s + 1);
  if (r.known)
    return r;
  const double rate = rate_ticks_ > 0.0 ? rate_ticks_ : status_rate_ticks_;
  if (rate > 0.0 && start.direction != 0) {
    r.known = true;
    r.exact = false;
    r.ticks = start.ticks + start.direction * rate;
    r.extrapolated = true;
    r.direction = start.direction;
  }
  return r;
}

bool
TiltSweepAssembler::ready(std::int64_t s) const
{
  Anchor start;
  if (!realAnchor(s, start))
    return false;
  const auto b = turns_.find(s + 1);
  const bool turn_after = b != turns_.end();
  if (!(turn_after && b->second.real)) {
    const auto t = tags_.find(s + 1);
    if (t == tags_.end())
      return false;
    if (!turn_after && t->second.direction != start.direction)
      return false; // a TURN frame may still come
  }
  // The previous tag must agree too, unless a turn lies between.
  auto prev = tags_.lower_bound(s);
  if (prev != tags_.begin()) {
    --prev;
    if (prev->second.direction != start.direction && s - prev->first <= static_cast<std::int64_t>(params_.history) &&
        !boundaryBetween(prev->first, s + 1))
      return false;
  }
  return true;
}

void
TiltSweepAssembler::detectLostTurns(std::int64_t s, bool aged)
{
  const auto check = [this](std::map<std::int64_t, Tag>::const_iterator lo,
                            std::map<std::int64_t, Tag>::const_iterator hi) {
    if (lo == tags_.end() || hi == tags_.end() || lo->first >= hi->first)
      return;
    const std::int64_t p = lo->first, q = hi->first;
    if (lo->second.direction == hi->second.direction || q - p > static_cast<std::int64_t>(params_.history) ||
        boundaryBetween(p, q + 1))
      return;
    std::int64_t b = q;
    const double rate = rate_ticks_ > 0.0 ? rate_ticks_ : status_rate_ticks_;
    if (q > p + 1 && rate > 0.0) {
      const double dp = static_cast<double>(hi->second.ticks - lo->second.ticks) / (lo->second.direction * rate);
      b = static_cast<std::int64_t>(std::llround((static_cast<double>(p + q) + dp) / 2.0));
    }
    std::int64_t lowest = p + 1;
    if (have_final_)
      lowest = std::max(lowest, last_final_ + 1);
    b = std::clamp(b, std::min(lowest, q), q);
    turns_.emplace(b, Turn{false, 0, hi->second.direction});
    ++stats_.turns_lost;
  };
  // Pair (tag before s, first tag at or after s).
  auto ge = tags_.lower_bound(s);
  if (ge != tags_.begin() && ge != tags_.end())
    check(std::prev(ge), ge);
  if (aged) { // pair (last tag at or before s, first tag after s)
    auto gt = tags_.upper_bound(s);
    if (gt != tags_.begin() && gt != tags_.end())
      check(std::prev(gt), gt);
  }
}

void
TiltSweepAssembler::process(bool flushing)
{
  while (!pending_.empty()) {
    const std::int64_t s = pending_.front().seq;
    const bool aged = flushing || ref_ - s >= params_.max_wait || pending_.size() > params_.history;
    if (!aged && !ready(s))
      break;
    detectLostTurns(s, aged);
    Pending p = std::move(pending_.front());
    pending_.pop_front();
    finalize(p);
  }
  prune();
}

void
TiltSweepAssembler::finalize(const Pending& p)
{
  const std::int64_t s = p.seq;
  // Close the sweep at every turn passed since the last one.
  for (auto it = have_frontier_ ? turns_.upper_bound(frontier_) : turns_.begin(); it != turns_.end() && it->first <= s;
       it = turns_.upper_bound(frontier_)) {
    closeSweep(it->second.real ? SweepEnd::Turn : SweepEnd::LostTurn, it->first - 1);
    frontier_ = it->first;
    have_frontier_ = true;
  }
  last_final_ = s;
  have_final_ = true;

  const int n = static_cast<int>(p.ranges.size());
  const Anchor start = startAnchor(s);
  const Anchor end = start.known ? endAnchor(s, start) : Anchor{};
  const Geometry* g = geometry(n);
  if (!start.known || !end.known) {
    ++stats_.telegrams_dropped_no_tag;
  } else if (g == nullptr || (sweep_open_ && n != width_)) {
    ++stats_.telegrams_bad;
  } else {
    ++stats_.telegrams_used;
    if (tags_.count(s) != 0)
      ++stats_.tags_matched;
    else
      ++stats_.tags_missing;
    if (end.extrapolated)
      ++stats_.telegrams_extrapolated;
    else if (start.exact && end.exact)
      ++stats_.telegrams_exact;
    else
      ++stats_.telegrams_interpolated;
    if (start.exact && end.exact && end.ticks != start.ticks)
      rate_ticks_ = std::abs(end.ticks - start.ticks);
    if (!sweep_open_) {
      sweep_open_ = true;
      width_ = n;
      if (!sweep_started_at_turn_)
        sweep_first_ = s;
      sweep_timestamp_ = p.timestamp_ns;
    }
    std::vector<PointScan> row(n);
    const double th0 = start.ticks * kTickRadians, th1 = end.ticks * kTickRadians;
    const double mo = params_.mirror_offset;
    const auto line = static_cast<std::uint32_t>(s - sweep_first_);
    for (int j = 0; j < n; ++j) {
      const double theta = th0 + (th1 - th0) * g->fraction[j];
      const float r = p.ranges[j];
      PointScan& q = row[j];
      q = nanPoint(static_cast<std::uint16_t>(j), line, static_cast<float>(theta));
      if (!std::isfinite(r))
        continue;
      const double c = std::cos(theta), sn = std::sin(theta);
      // R(theta) * ((0, 0, mo) + r d(a)) with d(a) = (sin a, -cos a, 0).
      const double x = static_cast<double>(r) * g->sin_a[j], y = -static_cast<double>(r) * g->cos_a[j];
      q.x = static_cast<float>(x * c - mo * sn);
      q.y = static_cast<float>(y);
      q.z = static_cast<float>(x * sn + mo * c);
      q.range = r;
    }
    if (line_output_ && (sweep_started_at_turn_ || params_.keep_partial)) {
      AssembledLine out;
      out.cloud.reset(new Cloud);
      out.cloud->points.assign(row.begin(), row.end());
      out.cloud->width = static_cast<std::uint32_t>(n);
      out.cloud->height = 1;
      out.cloud->is_dense = false;
      out.measurement = s;
      out.timestamp_ns = p.timestamp_ns;
      out.sweep = static_cast<std::uint32_t>(stats_.sweeps); // the next sweep emitted is this one
      out.row = line;
      out.cloud->header.seq = out.sweep;
      out.cloud->header.stamp = static_cast<std::uint64_t>(std::max<std::int64_t>(p.timestamp_ns, 0) / 1000);
      lines_.push_back(std::move(out));
    }
    rows_[s] = std::move(row);
  }
  const auto next = turns_.find(s + 1);
  if (next != turns_.end() && (!have_frontier_ || s + 1 > frontier_)) {
    closeSweep(next->second.real ? SweepEnd::Turn : SweepEnd::LostTurn, s);
    frontier_ = s + 1;
    have_frontier_ = true;
  }
}

void
TiltSweepAssembler::closeSweep(SweepEnd end, std::int64_t end_seq)
{
  if (sweep_open_ && !rows_.empty()) {
    const bool partial = !sweep_started_at_turn_ || end == SweepEnd::EndOfStream;
    const std::int64_t first = sweep_started_at_turn_ ? sweep_first_ : rows_.begin()->first;
    const std::int64_t last = end == SweepEnd::EndOfStream ? rows_.rbegin()->first : end_seq;
    if (partial && !params_.keep_partial) {
      ++stats_.sweeps_partial_dropped;
    } else if (last >= first) {
      AssembledSweep out;
      out.cloud.reset(new Cloud);
      const auto height = static_cast<std::uint32_t>(last - first + 1);
      out.cloud->resize(static_cast<std::size_t>(width_) * height);
      out.cloud->width = static_cast<std::uint32_t>(width_);
      out.cloud->height = height;
      out.cloud->is_dense = false;
      const float nan = std::numeric_limits<float>::quiet_NaN();
      for (std::uint32_t i = 0; i < height; ++i) {
        const auto it = rows_.find(first + i);
        PointScan* dst = &(*out.cloud)[static_cast<std::size_t>(i) * width_];
        if (it == rows_.end()) {
          ++out.rows_missing;
          for (int j = 0; j < width_; ++j)
            dst[j] = nanPoint(static_cast<std::uint16_t>(j), i, nan);
          continue;
        }
        for (int j = 0; j < width_; ++j) {
          dst[j] = it->second[j];
          dst[j].line = i;
        }
      }
      out.cloud->header.seq = static_cast<std::uint32_t>(stats_.sweeps);
      out.cloud->header.stamp = static_cast<std::uint64_t>(std::max<std::int64_t>(sweep_timestamp_, 0) / 1000);
      out.first_measurement = first;
      out.timestamp_ns = sweep_timestamp_;
      out.partial = partial;
      out.end = end;
      stats_.rows_missing += out.rows_missing;
      ++stats_.sweeps;
      ready_.push_back(std::move(out));
    }
  }
  rows_.clear();
  sweep_open_ = false;
  sweep_started_at_turn_ = end != SweepEnd::EndOfStream;
  sweep_first_ = end_seq + 1;
}

void
TiltSweepAssembler::prune()
{
  if (!have_final_)
    return;
  const std::int64_t keep_from = last_final_ - 2 * static_cast<std::int64_t>(params_.history);
  tags_.erase(tags_.begin(), tags_.lower_bound(keep_from));
  std::int64_t turn_keep = keep_from;
  if (have_frontier_)
    turn_keep = std::min(turn_keep, frontier_);
  turns_.erase(turns_.begin(), turns_.lower_bound(turn_keep));
}

} // namespace roomscan
