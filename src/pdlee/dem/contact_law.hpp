#pragma once
// The DEM pair law of every contact of a rigid sphere: with a PD particle, another sphere or a wall
// (Eq. 10-12; shared/reference/physics/method.md section 2). It is composed of sub-models, one
// file per kind, as LAMMPS's granular sub-models but chosen at compile time:
//  - normal: HertzNormal (hertz_normal.hpp), the only one;
//  - damping (contact.damping): RestitutionDamping, TsujiLammps2021Damping (contact_damping.hpp);
//  - tangential (contact.tangential): MindlinTangential, MindlinLammps2021 (mindlin_tangential.hpp);
//  - rolling (contact.rolling): NoRolling, ConstantTorqueRolling (rolling_resistance.hpp).
// Each sub-model is a value type with `name` (its schema choice), `from(ContactSpec)` (once per
// run) and its kind's inline per-pair functions. ContactLaw holds the choices as variants and
// hands the composed PairLaw<...> to a caller once per force call (visit): no pair branches on a
// choice. A new sub-model: docs/extending.md.
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "pdlee/core/vec3.hpp"
#include "pdlee/dem/contact_damping.hpp"
#include "pdlee/dem/hertz_normal.hpp"
#include "pdlee/dem/mindlin_tangential.hpp"
#include "pdlee/dem/rolling_resistance.hpp"
#include "pdlee/scenario/scenario.hpp"

namespace pdlee {

struct PairProps {
  double Estar = 0, Gstar = 0, Rstar = 0, mstar = 0;
};

struct PairForce {
  Vec3 on1;           // total force on body 1 (normal + tangential)
  Vec3 ft;            // its tangential part
  double fn = 0;      // normal force, > 0 pushes the bodies apart
  double stored = 0;  // elastic energy held by the contact: Hertz (8/15) E* sqrt(R*) delta^(5/2) + 1/2 K_t |xi|^2
};

// The pair law composed of one sub-model of each kind (Eq. 10-12). A value type, built per force
// call by ContactLaw::visit.
template <class Damping, class Tangential, class Rolling>
struct PairLaw {
  Damping damping;
  Tangential tangential;
  Rolling rolling;
  bool clip_attraction = false;  // never pull (F_n >= 0)

  // Pair force for overlap delta > 0, unit normal n from body 1 to body 2, and vrel, the velocity
  // of body 1's contact point relative to body 2's. xi is the contact's tangential spring.
  // Out of line, as the law was before the sub-models: GCC fuses multiplies and adds
  // (-ffp-contract=fast) across inlined calls, so inlining would change the last bits.
  [[nodiscard, gnu::noinline]] PairForce evaluate(const PairProps& p, double delta, Vec3 n, Vec3 vrel, Vec3& xi,
                                                  double dt) const {
    PairForce r;
    const double delta_dot = dot(vrel, n);  // > 0 approaching
    const Vec3 vt = vrel - delta_dot * n;
    const HertzNormal hn{p.Estar, p.Rstar, p.mstar};
    const double cn = damping.normal(hn, delta);
    r.fn = hn.elastic(delta) + cn * delta_dot;  // Eq. 10
    if (clip_attraction && r.fn < 0) r.fn = 0;
    const double kt = Tangential::stiffness(p.Gstar, p.Rstar, delta);
    r.ft = tangential.force(xi, n, vt, kt, damping.tangential(kt, p.mstar, cn), r.fn, dt);  // Eq. 11-12
    r.on1 = r.ft + (-r.fn) * n;
    // the spring's term first: GCC then fuses the multiply-add the earlier code had (same bits)
    r.stored = 0.5 * kt * dot(xi, xi) + hn.energy(delta);
    return r;
  }
  // The same without the normal damping (F_n = F_e, the Coulomb cap on it): restitution_of: grain,
  // whose damping is one dashpot per grain (SpherePdContact::compute_with). The tangential damping
  // is the sub-model's, with p.mstar.
  [[nodiscard, gnu::noinline]] PairForce evaluate_undamped_normal(const PairProps& p, double delta, Vec3 n, Vec3 vrel,
                                                                  Vec3& xi, double dt) const {
    PairForce r;
    const Vec3 vt = vrel - dot(vrel, n) * n;
    const HertzNormal hn{p.Estar, p.Rstar, p.mstar};
    r.fn = hn.elastic(delta);
    const double kt = Tangential::stiffness(p.Gstar, p.Rstar, delta);
    r.ft = tangential.force(xi, n, vt, kt, damping.tangential(kt, p.mstar, damping.normal(hn, delta)), r.fn, dt);
    r.on1 = r.ft + (-r.fn) * n;
    r.stored = 0.5 * kt * dot(xi, xi) + hn.energy(delta);
    return r;
  }
  // Rolling-resistance torque on body 1 for the relative spin omega_1 - omega_2.
  [[nodiscard]] Vec3 rolling_torque(double Rstar, double fn, Vec3 n, Vec3 omega_rel, double inertia, double dt) const {
    return rolling.torque(Rstar, fn, n, omega_rel, inertia, dt);
  }
  // Lever arm of a body of radius R for its contact-point velocity (a property of the tangential model).
  [[nodiscard]] static double velocity_lever(double R, double delta) { return Tangential::lever(R, delta); }
};

class ContactLaw {
 public:
  // The registry: one alternative per sub-model, named by its `name`, the schema's choice string.
  using Damping = std::variant<RestitutionDamping, TsujiLammps2021Damping>;  // contact.damping
  using Tangential = std::variant<MindlinTangential, MindlinLammps2021>;     // contact.tangential
  using Rolling = std::variant<NoRolling, ConstantTorqueRolling>;            // contact.rolling

  ContactLaw() = default;
  explicit ContactLaw(const ContactSpec& c);

  // Calls f with the composed PairLaw: the dispatch on the choices, once per call.
  template <class F>
  decltype(auto) visit(F&& f) const {
    return std::visit(
        [&]<class D, class T, class R>(const D& d, const T& t, const R& r) {
          return f(PairLaw<D, T, R>{d, t, r, clip_});
        },
        damping_, tangential_, rolling_);
  }

  // The choice strings of one kind (for the schema), in registry order.
  template <class Registry>
  static std::vector<std::string> names() {
    return []<class... Model>(std::variant<Model...>*) {
      return std::vector<std::string>{std::string(Model::name)...};
    }(static_cast<Registry*>(nullptr));
  }

  // A combination of choices the sub-models cannot make together, as LAMMPS's GranularModel::init()
  // rejects them by name: the contact key to blame and why; nullopt when the spec is good.
  struct Rejection {
    std::string key, message;
  };
  static std::optional<Rejection> rejects(const ContactSpec& c);

 private:
  Damping damping_;
  Tangential tangential_;
  Rolling rolling_;
  bool clip_ = false;
};

}  // namespace pdlee
