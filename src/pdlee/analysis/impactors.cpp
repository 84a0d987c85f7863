#include "pdlee/analysis/impactors.hpp"

#include <fmt/format.h>

#include <cmath>
#include <limits>

#include "pdlee/core/archive.hpp"
#include "pdlee/core/error.hpp"
#include "pdlee/solver/observers/columns.hpp"
#include "pdlee/solver/simulation.hpp"

namespace pdlee {

ImpactorLog::ImpactorLog(const Simulation& sim, const std::string& dir) {
  const auto& sc = sim.scenario();
  const auto& sp = sim.system().spheres;
  for (size_t k = 0; k < sp.size(); ++k) {
    Track t;
    t.v0 = sp[k].v;
    t.w0 = sp[k].omega;
    t.dir0 = norm(t.v0) > 0 ? normalized(t.v0) : Vec3{0, 0, -1};
    if (sc.impactors[k].aimed) t.aim_normal = sc.impactors[k].aim_normal;
    t.v_free = t.v0;
    tracks_.push_back(t);
  }
  free_row_every_ = sc.time.end / 1000;
  if (dir.empty() || sp.empty()) return;
  csv_.create(dir + "/impactors.csv");
  csv_.out()
      << "time,step,dt,impactor,x,y,z,vx,vy,vz,wx,wy,wz,fx,fy,fz,normal_force,penetration,max_overlap,pd_contacts,"
         "other_contacts,work_on_target\n";
  for (size_t k = 0; k < sp.size(); ++k) row(sim, k);
}

void ImpactorLog::row(const Simulation& sim, size_t k) {
  if (!csv_.is_open()) return;
  const Sphere& s = sim.system().spheres[k];
  const auto& st = sim.sphere_contact().sphere_states()[k];
  const Track& t = tracks_[k];
  const double pen = t.touching ? t.penetration(s.x) : 0.0;
  csv_.out() << fmt::format(
      "{:.10g},{},{:.6g},{},{:.10g},{:.10g},{:.10g},{:.10g},{:.10g},{:.10g},{:.10g},{:.10g},{:.10g},{:.10g},{:.10g},{:."
      "10g},{:.10g},{:.10g},{:.10g},{},{},{:.10g}\n",
      sim.system().time, sim.system().step, sim.time_step().dt, k, s.x.x, s.x.y, s.x.z, s.v.x, s.v.y, s.v.z, s.omega.x,
      s.omega.y, s.omega.z, s.force.x, s.force.y, s.force.z, -dot(s.force, t.dir0), pen, st.max_overlap, st.pd_contacts,
      st.other_contacts, t.work_on_target);
}

void ImpactorLog::update(const Simulation& sim) {
  const auto& sp = sim.system().spheres;
  if (sp.empty()) return;
  const auto& states = sim.sphere_contact().sphere_states();
  const double t = sim.system().time, dt = sim.time_step().dt;
  bool any = false;
  for (size_t k = 0; k < sp.size(); ++k) {
    Track& tr = tracks_[k];
    const auto& st = states[k];
    const bool touching = st.pd_contacts + st.other_contacts > 0;
    tr.work_on_target += 0.5 * dt * (tr.power + st.target_power);  // trapezoid, like the contact work
    tr.power = st.target_power;
    const bool was = tr.touching;
    if (touching) {
      if (!was) {
        ++tr.contacts;
        if (tr.t_first < 0) {
          tr.t_first = t;
          tr.x_first = sp[k].x;
          tr.overlap_first = st.max_overlap;
          tr.v_in = tr.v_free;  // the velocity of the last step without contact
        }
      }
      if (tr.contacts == 1) tr.first_normal_impulse += dt * st.normal_force;
      tr.t_last = t;
      tr.contact_time += dt;
      tr.peak_force = std::max(tr.peak_force, norm(sp[k].force));
      tr.max_overlap = std::max(tr.max_overlap, st.max_overlap);
    }
    if (!touching) {
      tr.v_free = sp[k].v;
      if (was) tr.v_out = sp[k].v;  // the first step after a contact ends: free flight again
    }
    tr.touching = touching;
    if (touching && tr.contacts == 1) tr.max_penetration = std::max(tr.max_penetration, tr.penetration(sp[k].x));
    any = any || touching || was;  // the step after a contact ends is written too
  }
  if (any || t >= next_free_row_) {
    for (size_t k = 0; k < sp.size(); ++k) row(sim, k);
    if (!any) next_free_row_ = t + free_row_every_;
    csv_.out().flush();
  }
}

ImpactorLog::Rebound ImpactorLog::rebound(const Track& t) {
  constexpr double nan = std::numeric_limits<double>::quiet_NaN();
  Rebound r{"no_contact", {}, nan, nan, nan};
  if (t.contacts == 0) return r;
  // outward: against the normal force the grain exerted (the mean normal from it into the target)
  const double pn = norm(t.first_normal_impulse);
  r.normal = norm(t.aim_normal) > 0 ? t.aim_normal
             : pn > 0               ? (-1.0 / pn) * t.first_normal_impulse
                                    : -1.0 * normalized(t.v_in);
  if (t.touching) {
    r.status = "in_contact";
    return r;
  }
  const double vn_in = dot(t.v_in, r.normal), vn_out = dot(t.v_out, r.normal);
  if (!(vn_in < 0 && vn_out > 0)) {
    r.status = "moving_in";  // free again but not leaving the surface: it will touch again
    return r;
  }
  r.status = "rebounded";
  r.e_n = -vn_out / vn_in;
  r.speed_ratio = norm(t.v_out) / norm(t.v_in);
  const Vec3 vt_in = t.v_in - vn_in * r.normal;
  const double vt = norm(vt_in);
  if (vt > 1e-6 * norm(t.v_in)) r.e_t = dot(t.v_out, vt_in) / (vt * vt);  // signed: < 0 if reversed
  return r;
}

nlohmann::ordered_json ImpactorLog::summary(const Simulation& sim) const {
  nlohmann::ordered_json arr = nlohmann::ordered_json::array();
  const auto& sp = sim.system().spheres;
  const auto& sc = sim.scenario();
  for (size_t k = 0; k < sp.size(); ++k) {
    const Vec3 c = sc.impactors[k].aimed ? sim.aim_contact_points()[k] : Vec3{};
    const Row row{tracks_[k], sp[k], sc.impactors[k], c, rebound(tracks_[k])};
    nlohmann::ordered_json q;
    for (const auto& key : impactor_keys())  // the table: docs/outputs.md
      if (auto v = key.get(row); !v.is_discarded()) q[key.name] = std::move(v);
    arr.push_back(q);
  }
  return arr;
}

void ImpactorLog::Track::state(StateArchive& a) {
  static_assert(sizeof(Track) == 296 || sizeof(void*) != 8, "a member was added to Track: add it here");
  a(v0, w0, dir0, aim_normal, v_free, v_in, v_out, first_normal_impulse, peak_force, contact_time, t_first, t_last);
  a(max_penetration, max_overlap, work_on_target, power, x_first, overlap_first, contacts, touching);
}

void ImpactorLog::state(StateArchive& a, const std::string& dir) {
  a.tag("impactor_log");
  a.expect(tracks_.size(), "impactor count");
  a(tracks_, next_free_row_, free_row_every_);
  uint64_t size = csv_.durable_size();
  uint8_t open = csv_.is_open();
  a(open, size);
  if (a.reading() && open) csv_.reopen_at(dir + "/impactors.csv", size);
}

}  // namespace pdlee
