// The lockstep protocol, DDS-free (aar/lockstep.h; idl/PROTOCOL.md).
#include "aar/lockstep.h"

#include <algorithm>
#include <climits>
#include <limits>
#include <cstdio>

#include <nlohmann/json.hpp>

namespace aar {

namespace detail {
void Ports::close() {
  for (size_t i = 0; i < outputs_.size(); ++i)
    if (outputs_[i]->produced().empty() && !outputs_[i]->any_key())
      throw ScenarioError("participant '" + self_.name + "' (" + self_.role + ") declares the output " +
                          outputs_[i]->topic() + " without any key: declare the keys it writes with " +
                          "ctx.output<T>().produces(key) in declare()");
  closed_ = true;
}
}  // namespace detail

namespace lockstep {

std::string to_string(const WriterId& w) {
  std::string s;
  char b[4];
  for (size_t i = 0; i < w.size(); ++i) {
    std::snprintf(b, sizeof b, "%02x", w[i]);
    s += b;
    if (i == 11) s += '|';
  }
  return s;
}

std::string to_string(const Prefix& p) {
  std::string s;
  char b[4];
  for (size_t i = 0; i < p.size(); ++i) {
    std::snprintf(b, sizeof b, "%02x", p[i]);
    s += b;
    if (i % 4 == 3 && i + 1 < p.size()) s += '.';
  }
  return s;
}

// ---- refusals ---------------------------------------------------------------------

std::string RefusalCounts::summary() const {
  std::string s;
  for (const auto& [k, e] : counts_)
    s += (s.empty() ? "" : ", ") + k.first + " " + k.second + " " + std::to_string(e.n);
  return s;
}

std::string RefusalCounts::json() const {
  nlohmann::json j = nlohmann::json::object();
  for (const auto& [k, e] : counts_) j[k.first][k.second] = e.n;
  return j.dump();
}

std::optional<std::vector<uint32_t>> scenario_keys(const Scenario& sc, const std::string& topic) {
  std::vector<uint32_t> k;
  auto add = [&k](const std::vector<uint16_t>& ids) { k.insert(k.end(), ids.begin(), ids.end()); };
  if (topic == TopicTraits<msg::TankerState>::name) {
    k.push_back(1);
  } else if (topic == TopicTraits<msg::DrogueState>::name) {
    add(sc.drogue_ids());
  } else if (topic == TopicTraits<msg::WindSample>::name) {
    for (auto d : sc.drogue_ids()) k.push_back(wind_key(msg::BODY_DROGUE, d));
    for (auto r : sc.receiver_ids()) k.push_back(wind_key(msg::BODY_RECEIVER, r));
  } else if (topic == TopicTraits<msg::ReceiverState>::name || topic == TopicTraits<msg::RelativeMeasurement>::name ||
             topic == TopicTraits<msg::GuidanceCommand>::name || topic == TopicTraits<msg::DockingEvent>::name) {
    add(sc.receiver_ids());
  } else if (topic == TopicTraits<msg::TestSignal>::name || topic == TopicTraits<msg::Join>::name ||
             topic == TopicTraits<msg::StepDone>::name) {
    for (const auto& e : sc.roster()) k.push_back(e.index);
  } else {
    return std::nullopt;
  }
  return k;
}

// ---- owners -----------------------------------------------------------------------

Owners::Owners(uint32_t run_id, const std::vector<RosterEntry>& roster) : run_id_(run_id) {
  uint16_t top = 0;
  for (const auto& e : roster) {
    expected_[e.index] = e;
    top = std::max(top, e.index);
  }
  seen_.assign(static_cast<size_t>(top) + 1, false);
}

bool Owners::on_join(const msg::Join& j, const WriterId& writer) {
  if (j.header().run_id() != run_id_) return false;
  auto it = expected_.find(j.participant());
  if (it == expected_.end() || it->second.name != j.name().to_string() || it->second.role != j.role().to_string())
    return false;
  const Prefix p = prefix_of(writer);
  Who w;
  w.index = j.participant();
  w.name = it->second.name;
  w.role = it->second.role;
  w.host = j.host().to_string();
  w.pid = j.pid();
  last_ = nullptr;
  last_prefix_ = nullptr;
  who_[p] = w;
  if (!seen_[w.index]) {
    seen_[w.index] = true;
    ++identified_;
  }
  return true;
}

std::string Owners::missing() const {
  std::string s;
  for (const auto& [i, e] : expected_)
    if (!seen_[i]) s += (s.empty() ? "'" : ", '") + e.name + "' (" + e.role + ")";
  return s;
}

std::string Owners::describe(const Prefix& p) const {
  if (const Who* w = who(p))
    return "'" + w->name + "' (#" + std::to_string(w->index) + ", GUID prefix " + to_string(p) + ", pid " +
           std::to_string(w->pid) + " on " + w->host + ")";
  std::string extra = describe_unknown ? describe_unknown(p) : std::string();
  return "GUID prefix " + to_string(p) + " (not a roster participant" + (extra.empty() ? "" : ", " + extra) + ")";
}

std::string Owners::check(const char* topic, uint32_t key, uint32_t stamp, const WriterId& writer,
                          std::optional<Prefix>& owner) const {
  const Prefix p = prefix_of(writer);
  if (owner && *owner == p) return {};
  const std::string head = std::string("conflicting samples on ") + topic + " key " + std::to_string(key) + " stamp " +
                           std::to_string(stamp) + ": a sample from ";
  if (!who(p))
    return head + describe(p) + (owner ? ", whose owner is " + describe(*owner) : std::string(", which has no owner yet"));
  if (!owner) {
    owner = p;
    return {};
  }
  return head + describe(p) + ", which is not its owner " + describe(*owner);
}

std::string Owners::twice(const char* topic, uint32_t key, uint32_t stamp, const Prefix& owner) const {
  return std::string("conflicting samples on ") + topic + " key " + std::to_string(key) + " stamp " +
         std::to_string(stamp) + ": two different samples from its owner " + describe(owner);
}

// ---- secure start -----------------------------------------------------------------

SecureStart secure_start(const RosterEntry& self, const std::vector<RosterEntry>& roster,
                         const std::vector<RemoteView>& remotes, double since_s, double bound_s, double stagger_s) {
  SecureStart r;
  std::string stuck, missing;
  bool all = true;
  for (const auto& e : roster) {
    if (e.index == self.index) continue;
    bool ok = false, seen = false;
    double seen_s = 0;
    for (const auto& x : remotes) {
      if (x.name != e.name) continue;
      ok = ok || x.authenticated;
      seen = true;
      seen_s = std::max(seen_s, x.seen_s);
    }
    if (ok) continue;
    all = false;
    const std::string who = "'" + e.name + "'";
    missing += (missing.empty() ? "" : ", ") + who + (seen ? " (seen, handshake not complete)" : " (not seen)");
    if (seen && e.index < self.index && seen_s > bound_s)
      stuck += (stuck.empty() ? "" : ", ") + who + " (seen " + std::to_string(static_cast<int>(seen_s)) + " s ago)";
  }
  if (all) {
    r.kind = SecureStart::ready;
    return r;
  }
  if (!stuck.empty()) {
    r.kind = SecureStart::recreate;
    r.why = "the DDS Security handshake with " + stuck + " did not complete within " +
            std::to_string(bound_s).substr(0, 4) + " s";
    return r;
  }
  if (since_s > 2 * bound_s + stagger_s) {
    r.kind = SecureStart::recreate;
    r.why = "not authenticated with " + missing + " " + std::to_string(static_cast<int>(since_s)) +
            " s after creation";
    return r;
  }
  r.why = missing;
  return r;
}

// ---- Participant ------------------------------------------------------------------

Participant::Participant(detail::Ports& ports, Node& node, NodeContext& ctx)
    : ports_(ports),
      node_(node),
      ctx_(ctx),
      run_id_(ports.scenario().run_id()),
      index_(ports.self().index),
      owners_(ports.scenario().run_id(), ports.scenario().roster()),
      dt_(ports.scenario().dt()),
      end_(ports.scenario().end_step()),
      window_(ports.scenario().get<int>("run.window_steps")) {
  for (auto* in : ports_.inputs()) in->set_known_keys(scenario_keys(ports_.scenario(), in->topic()));
}

void Participant::on_join(const msg::Join& j, const WriterId& writer) {
  if (!owners_.on_join(j, writer)) {
    const bool foreign = j.header().run_id() != run_id_;
    note(TopicTraits<msg::Join>::name,
         Verdict{Verdict::refused, foreign ? refusal::foreign_run : refusal::unknown_key,
                 foreign ? "aar/Join: a Join for run " + std::to_string(j.header().run_id()) + " (this run is " +
                               std::to_string(run_id_) + ") from '" + j.name().to_string() + "': ignored"
                         : "aar/Join: #" + std::to_string(j.participant()) + " '" + j.name().to_string() + "' (" +
                               j.role().to_string() + ") is not in the roster: ignored"});
  }
}

msg::StepDone Participant::make_report(int64_t stamp, msg::DoneStatus st, const std::string& message) const {
  msg::StepDone d;
  lockstep::stamp(d.header(), run_id_, static_cast<uint32_t>(stamp), dt_);
  d.participant(index_);
  d.status(st);
  d.message(message.substr(0, 255));
  d.wall_step_s(0.0);
  return d;
}

msg::StepDone Participant::ok_report() {
  msg::StepDone d = make_report(done_, msg::DONE_OK, "");
  d.wall_step_s(wall_unreported_);
  wall_unreported_ = 0.0;
  return d;
}

StampPolicy Participant::policy() const {
  // Another participant may be a whole window ahead of us: its outputs up to
  // done_step + W are legitimate; later ones are from the future.
  return StampPolicy{run_id_, static_cast<uint32_t>(std::max<int64_t>(done_, 0) + window_)};
}

std::string Participant::call(int64_t k) {
  const auto& outs = ports_.outputs();
  for (auto* o : outs) o->open(true);
  try {
    if (k < 0) {
      node_.initialize(ctx_);
    } else {
      node_.step(ctx_, StepInfo{static_cast<uint32_t>(k), k * dt_, dt_, static_cast<uint32_t>(end_)});
    }
    for (auto* o : outs) o->open(false);
    for (auto* o : outs) o->flush(run_id_, static_cast<uint32_t>(k + 1), dt_);
  } catch (const std::exception& e) {
    for (auto* o : outs) {
      o->open(false);
      o->discard();
    }
    return (k < 0 ? std::string("initialize: ") : "step " + std::to_string(k) + ": ") + e.what();
  }
  return {};
}

std::string Participant::check_tick(const msg::Tick& t, const WriterId& writer) {
  // The Tick's owner is the time master (the roster's time_master entry, by its Join).
  std::string c;
  const auto* w = owners_.who(prefix_of(writer));
  if (w && w->role != "time_master")
    c = "conflicting samples on aar/Tick stamp " + std::to_string(t.header().step()) + ": a Tick from " +
        owners_.describe(prefix_of(writer)) + ", which is not the time master";
  else
    c = owners_.check(TopicTraits<msg::Tick>::name, 0, t.header().step(), writer, tick_owner_);
  if (!c.empty()) note(TopicTraits<msg::Tick>::name, Verdict{Verdict::conflict, nullptr, c});
  return c;
}

Participant::TickAction Participant::on_tick(const msg::Tick& t) {
  TickAction a;
  if (t.header().run_id() != run_id_) {
    a.kind = TickAction::ignored;
    a.message = "ignored a Tick for run " + std::to_string(t.header().run_id()) + " (this run is " +
                std::to_string(run_id_) + "): another run on this domain?";
    note(TopicTraits<msg::Tick>::name, Verdict{Verdict::refused, refusal::foreign_run, a.message});
    return a;
  }
  switch (t.state()) {
    case msg::RUN_ABORT:
      a.kind = TickAction::abort;
      a.message = t.reason().to_string();
      return a;
    case msg::RUN_STOP:
      a.kind = TickAction::stop;
      return a;
    case msg::RUN_INIT:
      if (!initialized_) {
        std::string err = call(-1);
        if (!err.empty()) {
          a.kind = TickAction::failed;
          a.message = err;
          a.report = make_report(0, msg::DONE_ERROR, err);
          return a;
        }
        initialized_ = true;
        done_ = 0;
        a.kind = TickAction::answer;
        a.report = make_report(0, msg::DONE_OK, "");
      } else if (done_ == 0) {
        a.kind = TickAction::answer;  // a duplicate grant: answer again
        a.report = make_report(0, msg::DONE_OK, "");
      }
      return a;
    case msg::RUN_STEP: {
      const int64_t k = t.header().step();
      const int64_t lim = std::max<int64_t>(k, t.window_end());
      if (!initialized_) {
        a.kind = TickAction::failed;
        a.message = "step " + std::to_string(k) + " granted before INIT reached this participant";
        return a;
      }
      if (k > done_) {
        a.kind = TickAction::failed;
        a.message = "step " + std::to_string(k) + " granted while this participant has only finished step " +
                    std::to_string(done_ - 1);
        return a;
      }
      const bool duplicate = k == last_k_ && lim == last_limit_;
      last_k_ = k;
      last_limit_ = lim;
      if (lim > limit_) {
        limit_ = lim;
        report_every_ = std::max<int64_t>(1, (lim - k + 1) / 2);
      }
      // A re-published grant: the master saw no progress; our report may be lost.
      if (duplicate) {
        a.kind = TickAction::answer;
        a.report = make_report(done_, msg::DONE_OK, "");
      }
      return a;
    }
    default:
      return a;
  }
}

std::optional<uint32_t> Participant::runnable(std::vector<std::string>* missing) const {
  if (!granted()) return std::nullopt;
  const auto k = static_cast<uint32_t>(done_);
  bool all = true;
  std::vector<uint32_t> keys;
  for (auto* in : ports_.inputs()) {
    if (!missing) {
      if (!in->complete(k)) return std::nullopt;
      continue;
    }
    keys.clear();
    if (!in->complete(k, &keys)) {
      all = false;
      for (auto key : keys) missing->push_back(std::string(in->topic()) + " key " + std::to_string(key));
    }
  }
  if (!all) return std::nullopt;
  return k;
}

std::string Participant::call_step(uint32_t k) { return call(k); }

std::optional<msg::StepDone> Participant::stepped(uint32_t k, double wall_s) {
  for (auto* in : ports_.inputs()) in->prune(k);
  done_ = static_cast<int64_t>(k) + 1;
  wall_unreported_ += wall_s;
  // Report every step in strict lockstep; in a window, every report_every steps, at the
  // window's end (the master needs it to move the window) and at the run's end.
  if (done_ > limit_ || done_ % report_every_ == 0 || done_ == end_) return ok_report();
  return std::nullopt;
}

// ---- Master -----------------------------------------------------------------------

Master::Master(Config cfg, const std::vector<RosterEntry>& roster)
    : cfg_(std::move(cfg)), pacer_(cfg_.pace, cfg_.dt) {
  for (const auto& e : roster) {
    Peer p;
    p.entry = e;
    peers_[e.index] = p;
  }
}

std::string Master::describe(const Peer& p) const {
  std::string s = "'" + p.entry.name + "' (" + p.entry.role;
  if (p.joined) s += ", pid " + std::to_string(p.pid) + " on " + p.host;
  return s + ")";
}

std::string Master::describe_writer(const Prefix& pre) const {
  for (const auto& [i, p] : peers_)
    if (p.joined && prefix_of(p.join_writer) == pre)
      return "'" + p.entry.name + "' (#" + std::to_string(i) + ", GUID prefix " + to_string(pre) + ", pid " +
             std::to_string(p.pid) + " on " + p.host + ")";
  std::string extra = describe_unknown ? describe_unknown(pre) : std::string();
  return "GUID prefix " + to_string(pre) + " (not a roster participant" + (extra.empty() ? "" : ", " + extra) + ")";
}

std::string Master::on_join(const msg::Join& j, const WriterId& writer, std::string* refusal, bool* accepted) {
  if (accepted) *accepted = false;
  auto refuse = [&](const char* reason, const std::string& why) {
    refusals_.add(TopicTraits<msg::Join>::name, reason, why);
    if (refusal) *refusal = why;
    return std::string();
  };
  if (j.header().run_id() != cfg_.run_id)
    return refuse(refusal::foreign_run, "ignored a Join from '" + j.name().to_string() + "' for run " +
                                            std::to_string(j.header().run_id()) + " (this run is " +
                                            std::to_string(cfg_.run_id) + "): another run on domain " +
                                            std::to_string(cfg_.domain) + "?");
  auto it = peers_.find(j.participant());
  if (it == peers_.end() || it->second.entry.name != j.name().to_string() ||
      it->second.entry.role != j.role().to_string()) {
    if (it != peers_.end() && it->second.joined && prefix_of(it->second.join_writer) != prefix_of(writer))
      return "conflicting samples on aar/Join key " + std::to_string(j.participant()) + " stamp " +
             std::to_string(j.header().step()) + ": a Join as '" + j.name().to_string() + "' (" + j.role().to_string() +
             ") from " + describe_writer(prefix_of(writer)) + " for the roster entry of " +
             describe_writer(prefix_of(it->second.join_writer));
    return refuse(refusal::unknown_key, "refused a Join: #" + std::to_string(j.participant()) + " '" +
                                            j.name().to_string() + "' (" + j.role().to_string() +
                                            ") is not in the roster of " + cfg_.origin);
  }
  Peer& p = it->second;
  if (j.vehicle_id() != p.entry.vehicle_id)
    return refuse(refusal::unknown_key, "refused a Join: #" + std::to_string(j.participant()) + " '" +
                                            j.name().to_string() + "' serves vehicle " +
                                            std::to_string(j.vehicle_id()) + ", but the roster of " + cfg_.origin +
                                            " gives it vehicle " + std::to_string(p.entry.vehicle_id));
  if (p.joined) {
    if (p.join_writer == writer) return {};
    const bool recreated = phase_ == Phase::joining && prefix_of(p.join_writer) != prefix_of(writer) &&
                           j.pid() == p.pid && j.host().to_string() == p.host;
    if (!recreated)
      return "participant " + describe(p) + " joined a second time, from another writer (" +
             describe_writer(prefix_of(writer)) + ", pid " + std::to_string(j.pid()) + " on " + j.host().to_string() +
             "; conflicting samples on aar/Join key " + std::to_string(j.participant()) +
             "): one process per roster entry; stop the duplicate";
    // The same process made a fresh DDS participant before INIT (a security handshake
    // that did not complete): its new Join replaces the first.
    ++p.recreations;
    p.has_done_writer = false;
  }
  p.joined = true;
  p.pid = j.pid();
  p.host = j.host().to_string();
  p.join_writer = writer;
  if (accepted) *accepted = true;
  if (p.early_done) {
    msg::StepDone d = *p.early_done;
    p.early_done.reset();
    return on_done(d, p.early_writer, refusal);
  }
  return {};
}

std::string Master::on_done(const msg::StepDone& d, const WriterId& writer, std::string* refusal) {
  if (d.header().run_id() != cfg_.run_id) {
    refusals_.add(TopicTraits<msg::StepDone>::name, refusal::foreign_run,
                  "ignored a StepDone for run " + std::to_string(d.header().run_id()));
    return {};
  }
  auto it = peers_.find(d.participant());
  if (it == peers_.end()) {
    const std::string why = "ignored a StepDone from roster index " + std::to_string(d.participant()) +
                            " (not in the roster)";
    refusals_.add(TopicTraits<msg::StepDone>::name, refusal::unknown_key, why);
    if (refusal) *refusal = why;
    return {};
  }
  Peer& p = it->second;
  if (!p.joined) {  // its Join may still be on the way: judged when it comes
    p.early_done = d;
    p.early_writer = writer;
    return {};
  }
  const auto stamp = static_cast<int64_t>(d.header().step());
  if (prefix_of(writer) != prefix_of(p.join_writer))
    return "conflicting samples on aar/StepDone key " + std::to_string(d.participant()) + " stamp " +
           std::to_string(stamp) + ": a sample from " + describe_writer(prefix_of(writer)) +
           ", which is not its owner " + describe_writer(prefix_of(p.join_writer));
  if (p.has_done_writer && p.done_writer != writer)
    return "participant " + describe(p) + " answers from two StepDone writers (" + to_string(p.done_writer) + ", " +
           to_string(writer) + "): two processes run as one roster entry; stop the duplicate";
  p.done_writer = writer;
  p.has_done_writer = true;
  if (d.status() == msg::DONE_ERROR) return "participant " + describe(p) + " failed: " + d.message().to_string();
  if (stamp > max_stamp_)
    return "participant " + describe(p) + " reported outputs stamped " + std::to_string(stamp) +
           (max_stamp_ < 0 ? std::string(" before INIT")
                           : " while only stamp " + std::to_string(max_stamp_) + " was granted") +
           " (steps out of order)";
  if (stamp > p.done_step) {
    p.done_step = stamp;
    p.wall_step_s += d.wall_step_s();
  }
  return {};
}

std::string Master::on_lost(const WriterId& writer) const {
  if (phase_ == Phase::stopped || phase_ == Phase::aborted) return {};
  for (const auto& [idx, p] : peers_)
    if ((p.has_done_writer && p.done_writer == writer) || (p.joined && p.join_writer == writer))
      return "participant " + describe(p) +
             " lost: its liveliness expired (process died, hung hard, or its network link is gone)";
  return {};
}

int64_t Master::min_done() const {
  int64_t m = INT64_MAX;
  for (const auto& [i, p] : peers_) m = std::min(m, p.done_step);
  return m;
}

std::string Master::late(int64_t below) const {
  std::string s;
  for (const auto& [i, p] : peers_)
    if (p.done_step < below) s += (s.empty() ? "" : ", ") + describe(p);
  return s;
}

msg::Tick Master::tick(msg::RunState state, uint32_t step, const std::string& reason, uint32_t window_end) const {
  msg::Tick t;
  stamp(t.header(), cfg_.run_id, step, cfg_.dt);
  t.state(state);
  t.end_step(cfg_.end_step);
  t.dt(cfg_.dt);
  t.reason(reason.substr(0, 255));
  t.window_end(std::max(step, window_end));
  return t;
}

Master::Action Master::publish(msg::RunState state, uint32_t step, double now_s, bool regrant, uint32_t window_end) {
  Action a;
  a.kind = Action::publish;
  a.tick = tick(state, step, "", window_end);
  a.regrant = regrant;
  if (regrant) ++regrants_;
  last_publish_ = now_s;
  return a;
}

Master::Action Master::grant(double now_s) {
  current_step_ = static_cast<uint32_t>(done_);
  int64_t hi = std::min<int64_t>(done_ + cfg_.window - 1, static_cast<int64_t>(cfg_.end_step) - 1);
  if (pacer_.on()) hi = std::max<int64_t>(done_, std::min(hi, pacer_.due_step(now_s)));  // only steps due
  window_end_ = static_cast<uint32_t>(hi);
  max_stamp_ = static_cast<int64_t>(window_end_) + 1;
  return publish(msg::RUN_STEP, current_step_, now_s, false, window_end_);
}

Master::Action Master::abort(const std::string& reason) {
  phase_ = Phase::aborted;
  Action a;
  a.kind = Action::abort;
  a.reason = reason;
  a.tick = tick(msg::RUN_ABORT, current_step_, reason);
  return a;
}

Master::Action Master::advance(double now_s) {
  if (!started_) {
    started_ = true;
    t_start_ = now_s;
  }
  switch (phase_) {
    case Phase::joining: {
      size_t joined = 0;
      for (const auto& [i, p] : peers_) joined += p.joined;
      if (joined == peers_.size()) {
        phase_ = Phase::init;
        max_stamp_ = 0;
        t_init_ = now_s;
        return publish(msg::RUN_INIT, 0, now_s, false);
      }
      if (now_s - t_start_ > cfg_.join_timeout_s) {
        std::string missing;
        for (const auto& [i, p] : peers_)
          if (!p.joined) missing += (missing.empty() ? "" : ", ") + p.entry.name + " (" + p.entry.role + ")";
        Action a = abort("roster incomplete after " + std::to_string(static_cast<int>(cfg_.join_timeout_s)) +
                         " s; missing: " + missing + ". Start them with --scenario " + cfg_.origin + " on domain " +
                         std::to_string(cfg_.domain));
        a.roster = true;
        return a;
      }
      return {};
    }
    case Phase::init: {
      if (min_done() >= 0) {
        phase_ = Phase::stepping;
        done_ = 0;
        t_progress_ = now_s;
        if (cfg_.end_step == 0) {
          phase_ = Phase::stopped;
          Action a;
          a.kind = Action::stop;
          a.tick = tick(msg::RUN_STOP, 0, "");
          return a;
        }
        if (pacer_.on()) pacer_.start(now_s);  // the schedule starts at the first grant
        return grant(now_s);
      }
      if (now_s - t_init_ > cfg_.deadline_s)
        return abort("step 0 (INIT) missed its deadline of " + std::to_string(cfg_.deadline_s) +
                     " s: no answer from " + late(0) +
                     " (hung, or waiting for an input that never came; see its log)");
      if (now_s - last_publish_ > cfg_.regrant_s) return publish(msg::RUN_INIT, 0, now_s, true);
      return {};
    }
    case Phase::stepping: {
      const int64_t m = min_done();
      for (const auto& [i, p] : peers_) max_lead_ = std::max(max_lead_, p.done_step - m);
      if (pacer_.on()) return advance_paced(now_s, m);
      if (m > done_) {
        done_ = m;
        t_progress_ = now_s;
        if (done_ >= static_cast<int64_t>(cfg_.end_step)) {
          phase_ = Phase::stopped;
          Action a;
          a.kind = Action::stop;
          a.progressed = true;
          a.tick = tick(msg::RUN_STOP, cfg_.end_step, "");
          return a;
        }
        Action a = grant(now_s);
        a.progressed = true;
        return a;
      }
      if (now_s - t_progress_ > cfg_.deadline_s)
        return abort("step " + std::to_string(done_) + " missed its deadline of " + std::to_string(cfg_.deadline_s) +
                     " s: no answer from " + late(done_ + 1) +
                     " (hung, or waiting for an input that never came; see its log)");
      // Lost samples: re-publish the current grant (participants answer idempotently).
      if (now_s - last_publish_ > cfg_.regrant_s)
        return publish(msg::RUN_STEP, current_step_, now_s, true, window_end_);
      return {};
    }
    default:
      return {};
  }
}

// Paced stepping (aar/pacing.h): a grant goes out when its step is due and the window
// allows it; STOP when every step is done and t = end_step dt is due. While every granted
// step is done and the next one is not yet due, nothing is outstanding: no deadline and
// no re-grant runs (the deadline counts from the grant that made a step outstanding).
Master::Action Master::advance_paced(double now_s, int64_t m) {
  const auto end = static_cast<int64_t>(cfg_.end_step);
  const int64_t w = cfg_.window;
  Action a;
  if (m > done_) {
    pacer_.grantable(std::min(done_ + w - 1, end - 1), std::min(m + w - 1, end - 1), now_s);
    if (m >= end) pacer_.grantable(end - 1, end, now_s);  // STOP
    done_ = m;
    a.progressed = true;
  }
  if (done_ >= end) {
    if (now_s < pacer_.due_s(end)) return a;  // wait for t = end_step dt
    phase_ = Phase::stopped;
    a.kind = Action::stop;
    a.tick = tick(msg::RUN_STOP, cfg_.end_step, "");
    return a;
  }
  const bool outstanding = done_ <= static_cast<int64_t>(window_end_);
  const int64_t hi = std::min({done_ + w - 1, end - 1, pacer_.due_step(now_s)});
  if (hi > static_cast<int64_t>(window_end_)) {
    if (!outstanding || a.progressed) t_progress_ = now_s;
    Action g = grant(now_s);
    g.progressed = a.progressed;
    return g;
  }
  if (a.progressed) t_progress_ = now_s;
  if (!outstanding) return a;
  if (now_s - t_progress_ > cfg_.deadline_s)
    return abort("step " + std::to_string(done_) + " missed its deadline of " + std::to_string(cfg_.deadline_s) +
                 " s: no answer from " + late(done_ + 1) +
                 " (hung, or waiting for an input that never came; see its log)");
  if (now_s - last_publish_ > cfg_.regrant_s) {
    Action r = publish(msg::RUN_STEP, current_step_, now_s, true, window_end_);
    r.progressed = a.progressed;
    return r;
  }
  return a;
}

double Master::wake_s() const {
  if (!pacer_.on() || phase_ != Phase::stepping) return std::numeric_limits<double>::infinity();
  const auto end = static_cast<int64_t>(cfg_.end_step);
  if (done_ >= end) return pacer_.due_s(end);
  const int64_t next = static_cast<int64_t>(window_end_) + 1;
  if (next <= std::min(done_ + cfg_.window - 1, end - 1)) return pacer_.due_s(next);
  return std::numeric_limits<double>::infinity();  // waiting for the participants
}

}  // namespace lockstep
}  // namespace aar
