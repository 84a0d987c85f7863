#include "pdlee/dem/contact_law.hpp"

#include <stdexcept>

namespace pdlee {

namespace {

// The registry alternative named `name`, built from the spec (the schema admits only these names).
template <class Registry>
Registry by_name(std::string_view name, const ContactSpec& c) {
  std::optional<Registry> r;
  [&]<class... Model>(std::variant<Model...>*) {
    ((Model::name == name ? void(r.emplace(Model::from(c))) : void()), ...);
  }(static_cast<Registry*>(nullptr));
  if (!r) throw std::logic_error("no contact sub-model named '" + std::string(name) + "'");
  return *r;
}

}  // namespace

ContactLaw::ContactLaw(const ContactSpec& c)
    : damping_(by_name<Damping>(c.damping, c)),
      tangential_(by_name<Tangential>(c.tangential, c)),
      rolling_(by_name<Rolling>(c.rolling, c)),
      clip_(c.clip_attraction) {}

std::optional<ContactLaw::Rejection> ContactLaw::rejects(const ContactSpec& c) {
  // LAMMPS 2021's damping and its tangential law were compared with LAMMPS as one law; with
  // pdlee's tangential law they would be neither LAMMPS nor pdlee.
  if (c.damping == TsujiLammps2021Damping::name && c.tangential != MindlinLammps2021::name)
    return Rejection{"damping",
                     "damping: tsuji_lammps2021 is LAMMPS 29Sep2021's law; "
                     "give tangential: mindlin_lammps2021 with it"};
  // The grain reading shares one restitution damping among a grain's contacts with the grain's mass.
  if (c.grain_restitution && c.damping != RestitutionDamping::name)
    return Rejection{"restitution_of", "restitution_of: grain needs damping: restitution"};
  if (c.grain_restitution && !c.pair_mass)
    return Rejection{"restitution_of",
                     "restitution_of: grain sets the damping's mass itself (the grain's); leave effective_mass: pair"};
  if (c.rolling == NoRolling::name && c.rolling_friction > 0)
    return Rejection{"rolling_friction",
                     "rolling_friction acts only with a rolling model: give rolling: constant_torque"};
  return std::nullopt;
}

}  // namespace pdlee
