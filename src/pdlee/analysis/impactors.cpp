#include "pdlee/analysis/impactors.hpp"

#include <fmt/format.h>

#include "pdlee/core/error.hpp"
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
    // normal restitution: along the aim normal when aimed, else along the line of flight
    t.normal = sc.impactors[k].aimed ? sc.impactors[k].aim_normal : -1.0 * t.dir0;
    tracks_.push_back(t);
  }
  free_row_every_ = sc.time.end / 1000;
  if (dir.empty() || sp.empty()) return;
  csv_.open(dir + "/impactors.csv");
  if (!csv_) throw IoError("cannot write " + dir + "/impactors.csv");
  csv_ << "time,step,dt,impactor,x,y,z,vx,vy,vz,wx,wy,wz,fx,fy,fz,normal_force,penetration,max_overlap,pd_contacts,"
          "other_contacts,work_on_target\n";
  for (size_t k = 0; k < sp.size(); ++k) row(sim, k);
}

void ImpactorLog::row(const Simulation& sim, size_t k) {
  if (!csv_.is_open()) return;
  const Sphere& s = sim.system().spheres[k];
  const auto& st = sim.sphere_contact().sphere_states()[k];
  const Track& t = tracks_[k];
  const double pen = t.touching ? t.penetration(s.x) : 0.0;
  csv_ << fmt::format(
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
        }
      }
      tr.t_last = t;
      tr.contact_time += dt;
      tr.peak_force = std::max(tr.peak_force, norm(sp[k].force));
      tr.max_overlap = std::max(tr.max_overlap, st.max_overlap);
    }
    tr.touching = touching;
    if (touching && tr.contacts == 1) tr.max_penetration = std::max(tr.max_penetration, tr.penetration(sp[k].x));
    any = any || touching || was;  // the step after a contact ends is written too
  }
  if (any || t >= next_free_row_) {
    for (size_t k = 0; k < sp.size(); ++k) row(sim, k);
    if (!any) next_free_row_ = t + free_row_every_;
    csv_.flush();
  }
}

nlohmann::ordered_json ImpactorLog::summary(const Simulation& sim) const {
  nlohmann::ordered_json arr = nlohmann::ordered_json::array();
  const auto& sp = sim.system().spheres;
  const auto& sc = sim.scenario();
  for (size_t k = 0; k < sp.size(); ++k) {
    const Track& tr = tracks_[k];
    const Sphere& s = sp[k];
    nlohmann::ordered_json q;
    q["diameter"] = 2 * s.radius;
    q["mass"] = s.mass;
    q["initial_velocity"] = {tr.v0.x, tr.v0.y, tr.v0.z};
    if (sc.impactors[k].aimed) {
      const Vec3 p = sc.impactors[k].aim_point;
      q["aim_point"] = {p.x, p.y, p.z};
      const Vec3 c = sim.aim_contact_points()[k];
      q["predicted_first_contact"] = {c.x, c.y, c.z};  // on the particles' envelope
    }
    q["peak_contact_force"] = tr.peak_force;
    q["contact_duration"] = tr.contact_time;
    q["first_contact_time"] = tr.t_first < 0 ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(tr.t_first);
    q["contact_episodes"] = tr.contacts;
    q["max_penetration"] = tr.max_penetration;
    q["max_overlap"] = tr.max_overlap;
    q["rebound_velocity"] = {s.v.x, s.v.y, s.v.z};
    q["rebound_speed"] = norm(s.v);
    const double vin = dot(tr.v0, tr.normal);
    q["restitution"] = vin != 0 ? -dot(s.v, tr.normal) / vin : 0.0;  // normal coefficient
    q["final_spin"] = {s.omega.x, s.omega.y, s.omega.z};
    q["work_on_target"] = tr.work_on_target;
    q["kinetic_energy_lost"] = 0.5 * s.mass * (dot(tr.v0, tr.v0) - dot(s.v, s.v)) +
                               0.5 * s.inertia * (dot(tr.w0, tr.w0) - dot(s.omega, s.omega));
    arr.push_back(q);
  }
  return arr;
}

}  // namespace pdlee
