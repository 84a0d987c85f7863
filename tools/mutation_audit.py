#!/usr/bin/python3
"""Mutation audit: does the test suite catch one-line defects on the paths a refactor touches?

usage: tools/mutation_audit.py [--list] [--only ID[,ID...]] [--keep-going] [--jobs N]
                               [--scratch DIR] [--report PATH] [--test-timeout S]

Each mutation below (MUTATIONS) is a real one-line defect that compiles: a file, an exact text
that must occur there exactly once, its replacement, and one line saying what defect it models.
For each selected mutation the audit

  1. copies the tracked and the untracked, not ignored files of this checkout (what
     `git ls-files --cached --others --exclude-standard` lists) into SCRATCH/src, leaving files
     whose content is unchanged alone, so that one persistent build folder, SCRATCH/build,
     rebuilds only what a mutation touches;
  2. applies the mutation there (never in this checkout, which is only read);
  3. builds (cmake --build, Release, no benchmarks, warnings not errors: a defect that only
     leaves a parameter unused must not count as caught) and runs the whole ctest suite (ctest -j N);
  4. records `caught` (the build or some test fails: the failing tests are named) or `survived`,
     and restores the file (its new time stamp makes the next build recompile it).

A mutation whose text is not found, or found more than once, is `not applicable` and counts as a
failure of the list: the code moved, so update the entry (each entry stands alone; `within`
narrows the search to the text after a given anchor, e.g. one function's signature). Before the
mutations the unmutated tree is built and tested: the audit stops (exit 2) if that fails.

By default ctest stops at the first failing test (--stop-on-failure), which is enough to call a
mutation caught; --keep-going runs the whole suite for every mutation and names every test that
catches it (what the table in docs/validation.md shows). Every selected mutation is always tried.

Prints a table, writes a JSON report (default SCRATCH/report.json) and exits 0 when every mutation
was caught, 1 when any survived or was not applicable, 2 when the baseline fails.

Time: the first run builds the tree from scratch (about 3 minutes on 2 cores); each mutation then
costs its rebuild (seconds for one .cpp, a minute or two for a header many files include) plus the
suite (10-45 s with -j2 depending on the load, less when it stops at the first failure). The
whole list with --keep-going took 29 minutes on this loaded 2-core machine (27 of 27 caught; the
table is in docs/validation.md). Only python3's standard library.
"""
import argparse
import dataclasses
import datetime
import json
import os
import re
import shutil
import subprocess
import sys
import time

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


@dataclasses.dataclass
class Mutation:
    id: str
    file: str      # relative to the repository root
    find: str      # exact text (any white space matches any), once in the file (after `within`, when given)
    replace: str
    defect: str    # the defect it models, one line
    within: str = ""  # optional anchor (must occur once); the search starts there


# One entry per mutation. When a refactor moves the code, update `find` (and `within`) to the new
# text of the same place; keep the defect the same. The first group is what the earlier audit
# found surviving (issue 14); the second, plausible defects on the same paths.
MUTATIONS = [
    # --- Eq. 6: the compressive yield stretch s_yc (pd.compression: capped) -----------------------
    Mutation("interface-yield-min", "src/pdlee/pd/build.cpp",
             "std::max(pa.yield_stretch, pc.yield_stretch)",
             "std::min(pa.yield_stretch, pc.yield_stretch)",
             "an interface bond yields at the stronger side's s_yc, not the weaker side's"),
    Mutation("tile-forces-lane-yield", "src/pdlee/pd/bond_tiles.cpp",
             "c.psc, 8); if constexpr (Law::uses_yield) ys = _mm512_mask_i32gather_pd(zero, m, pi, c.pys, 8);",
             "c.psc, 8); if constexpr (Law::uses_yield) ys = cys;",
             "tiled force kernel: lanes of different material pairs use the tile's own s_yc"),
    Mutation("tile-forces-pair-yield", "src/pdlee/pd/bond_tiles.cpp",
             "sc = _mm512_set1_pd(c.psc[pair]); ys = _mm512_set1_pd(c.pys[pair]);",
             "sc = _mm512_set1_pd(c.psc[pair]);\n      ys = _mm512_set1_pd(c.pys[p0]);",
             "tiled force kernel: an entry joining two other materials takes the tile's own s_yc"),
    Mutation("tile-observe-lane-yield", "src/pdlee/pd/bond_tiles.cpp",
             "if constexpr (Law::uses_yield) ys = _mm512_mask_i32gather_pd(zero, m, pi, c.pys, 8);",
             "if constexpr (Law::uses_yield) ys = cys;",
             "tiled observers: lanes of different material pairs use the tile's own s_yc",
             within="void tile_observe("),
    Mutation("tile-observe-pair-yield", "src/pdlee/pd/bond_tiles.cpp",
             "ys = _mm512_set1_pd(c.pys[pair]);",
             "ys = _mm512_set1_pd(c.pys[p0]);",
             "tiled observers: an entry joining two other materials takes the tile's own s_yc",
             within="void tile_observe("),
    Mutation("rows-mixed-yield", "src/pdlee/pd/kernels.cpp",
             "Multi ? pys[mat[j]] : ys0",
             "ys0",
             "row kernel: a particle near an interface caps every bond at its row's first s_yc"),
    Mutation("capped-energy-plateau", "src/pdlee/pd/bond_law.hpp",
             "s_yc * fmadd(V(0.5), s_yc, s - s_yc)",
             "s_yc * fmadd(V(0.5), s_yc, s_yc - s)",
             "the capped law's energy below s_yc grows the wrong way (every kernel and observer reads it)"),
    Mutation("tile-observe-energy-is-force-stretch", "src/pdlee/pd/bond_tiles.cpp",
             "half_bond_energy(Lanes(cvv), Lanes(w), g, Lanes(c.st.sr0[q]))",
             "half_bond_energy(Lanes(cvv), Lanes(w), sf, Lanes(c.st.sr0[q]))",
             "tiled observers: the bond energy booked from the force stretch instead of the law's energy"),
    # --- DEM ----------------------------------------------------------------------------------------
    Mutation("hertz-energy-4-15", "src/pdlee/dem/hertz_normal.hpp",
             "8.0 / 15.0 * Estar",
             "4.0 / 15.0 * Estar",
             "HertzNormal::energy: half the stored energy (8/15 -> 4/15)"),
    Mutation("sphere-pd-mass-sphere", "src/pdlee/dem/pd_contact.cpp",
             "s.mass * pd_mass / (s.mass + pd_mass) : s.mass",
             "s.mass : s.mass",
             "sphere-PD damping uses m_s instead of the pair mass m_s m_p / (m_s + m_p)"),
    # --- time step, metrics, mass -------------------------------------------------------------------
    Mutation("stable-step-bond-factor", "src/pdlee/pd/kernels.cpp",
             "row[b.material[j]].c * b.bond_factor(q) * b.volume[i]",
             "row[b.material[j]].c * b.volume[i]",
             "stable_time_step ignores the per-bond factors (surface correction, partial volume)"),
    Mutation("mass-loss-threshold-ge", "src/pdlee/analysis/metrics.cpp",
             "f.damage[i] > threshold",
             "f.damage[i] >= threshold",
             "mass loss counts particles whose damage equals the threshold"),
    Mutation("mass-sphere-pi-6", "src/pdlee/pd/build.cpp",
             "std::numbers::pi / 6.0 : 1.0",
             "1.0 : 1.0",
             "pd.mass: sphere gives the cell mass rho dx^3 instead of rho pi/6 dx^3"),

    # --- plausible others on the same paths ---------------------------------------------------------
    Mutation("tile-force-coefficient", "src/pdlee/pd/bond_tiles.cpp",
             "tab[p] = b.pair[p].c * V2; tab[np + p] = b.pair[p].critical_stretch;",
             "tab[p] = 0.5 * b.pair[p].c * V2;\n    tab[np + p] = b.pair[p].critical_stretch;",
             "Eq. 2 in the tiled kernel: half the bond force coefficient c V^2"),
    Mutation("tile-force-bond-factor", "src/pdlee/pd/bond_tiles.cpp",
             "bond_force_magnitude(Lanes(cvv), Lanes(sf), Lanes(w)).v, y)",
             "bond_force_magnitude(Lanes(cvv), Lanes(sf), Lanes(1.0)).v, y)",
             "tiled force kernel: the partial-volume / surface factor left out"),
    Mutation("eq5-constant", "src/pdlee/pd/constants.hpp",
             "10.0 * Gc",
             "5.0 * Gc",
             "Eq. 5: s_c = sqrt(5 G_c / (pi c delta^5)) instead of 10 G_c"),
    Mutation("tile-released-energy", "src/pdlee/pd/bond_tiles.cpp",
             "Law::released_stretch(s[t], c.psc[p]), st.r0, w, c.V2)",
             "Law::released_stretch(s[t], c.psc[p]), st.r0, w, 2 * c.V2)",
             "tiled kernel: a broken bond releases twice its energy"),
    Mutation("tile-released-at-overshoot", "src/pdlee/pd/bond_tiles.cpp",
             "Law::released_stretch(s[t], c.psc[p])",
             "Law::released_stretch(s[t], s[t])",
             "tiled kernel: the own rule books the energy at the step's overshoot stretch, not at s_c"),
    Mutation("law-released-energy", "src/pdlee/pd/bond_law.hpp",
             "return 0.25 * c * sb * sb * r0 * w * vv;",
             "return 0.5 * c * sb * sb * r0 * w * vv;",
             "the energy a break releases, written once for every kernel, doubled"),
    Mutation("rows-released-energy", "src/pdlee/pd/kernels.cpp",
             "Law::released_stretch(s, p.critical_stretch), e.r0, w, V2)",
             "Law::released_stretch(s, p.critical_stretch), e.r0, w, 2 * V2)",
             "row kernel: a broken bond releases twice its energy"),
    Mutation("law-break-at-critical", "src/pdlee/pd/bond_law.hpp",
             "return greater(s, critical_stretch);",
             "return !less(s, critical_stretch);",
             "the own failure rule breaks a bond at exactly s_c (>= instead of >)"),
    Mutation("tile-repulsion-sign", "src/pdlee/pd/bond_tiles.cpp",
             "LinearRepulsion::force_magnitude(Lanes(k), Lanes(d0), Lanes(r)).v, y)",
             "LinearRepulsion::force_magnitude(Lanes(k), Lanes(r), Lanes(d0)).v, y)",
             "tiled kernel: a crushed bonded pair attracts instead of repelling"),
    Mutation("list-repulsion-factor", "src/pdlee/pd/contact.cpp",
             "const double fm = -LinearRepulsion::force_magnitude(stiffness(b, i, j), d0, r) / r;",
             "const double fm = -2.0 * LinearRepulsion::force_magnitude(stiffness(b, i, j), d0, r) / r;",
             "contact list: the repulsion twice as stiff as its energy"),
    # --- the laws and metrics of issue 14 ------------------------------------------------------------
    Mutation("plastic-yield-work", "src/pdlee/pd/bond_law.hpp",
             "select(moves, s_yc * (to - sp), V(0.0))",
             "select(moves, s_yc * (sp - to), V(0.0))",
             "PlasticBond::yield: the plastic work booked with the wrong sign"),
    Mutation("lammps-breaks-max", "src/pdlee/pd/bond_law.hpp",
             "return greater(s, min(s0_i, s0_j));",
             "return greater(s, max(s0_i, s0_j));",
             "LammpsBond: a bond fails against the larger s0 of its ends, not the smaller"),
    Mutation("lammps-next-s0-sign", "src/pdlee/pd/bond_law.hpp",
             "return s00 - alpha * smallest_stretch;",
             "return s00 + alpha * smallest_stretch;",
             "LammpsBond::next_s0: s0 = s00 + alpha s_min instead of s00 - alpha s_min"),
    Mutation("repulsion-energy-double", "src/pdlee/pd/bond_law.hpp",
             "return 0.5 * k * (d0 - r) * (d0 - r);",
             "return k * (d0 - r) * (d0 - r);",
             "LinearRepulsion::energy (scalar form): twice the stored energy of a crushed pair"),
    Mutation("interface-count-own-material", "src/pdlee/analysis/metrics.cpp",
             "g.interface_of[b.material[i] * nm + b.material[b.partner(i, k)]]",
             "g.interface_of[b.material[i] * nm + b.material[i]]",
             "broken bonds per interface looked up with the particle's own material twice"),
    Mutation("picture-vector-magnitude", "src/pdlee/analysis/field_table.cpp",
             "return std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2]);",
             "return std::sqrt(q[0] * q[0] + q[1] * q[1]);",
             "pictures of a vector field drop its z component"),
    Mutation("delaminated-area-half", "src/pdlee/analysis/metrics.cpp",
             "0.5 * static_cast<double>(broken_directed) / g.cross_bonds_per_area",
             "static_cast<double>(broken_directed) / g.cross_bonds_per_area",
             "delaminated area counts each broken bond twice (both directed copies)"),
    Mutation("layer-damage-mean", "src/pdlee/analysis/metrics.cpp",
             "mean[l] / static_cast<double>(g.layer_particles[l])",
             "mean[l] / static_cast<double>(g.layer_particles[l] + 1)",
             "damage per layer divided by one particle too many"),
    Mutation("field-stress-order", "src/pdlee/analysis/field_table.cpp",
             "constexpr int kTensorFromSix[9] = {0, 3, 5, 3, 1, 4, 5, 4, 2};",
             "constexpr int kTensorFromSix[9] = {0, 3, 5, 4, 1, 3, 5, 4, 2};",
             "VTU stress tensor: two components swapped against their names"),
    Mutation("tile-damage-weight", "src/pdlee/pd/bond_tiles.cpp",
             "load_j(m, c.vol, en, idx)};",
             "_mm512_set1_pd(1.0)};",
             "Eq. 7 in the tiled observers: an intact partner counts 1, not its volume V_j"),
    Mutation("mindlin-kt-4", "src/pdlee/dem/mindlin_tangential.hpp",
             "return 8.0 * Gstar",
             "return 4.0 * Gstar",
             "Eq. 11: K_t = 4 G* a instead of 8 G* a"),
    Mutation("coulomb-cap-2mu", "src/pdlee/dem/mindlin_tangential.hpp",
             "mu * std::max(fn, 0.0), dt, sliding",
             "2.0 * mu * std::max(fn, 0.0), dt, sliding",
             "Eq. 12: the Coulomb cap at 2 mu F_n"),
    Mutation("tangential-damping-dropped", "src/pdlee/dem/contact_damping.hpp",
             "double tangential(double kt, double mstar, double /*cn*/) const { return coefficient(beta, kt, mstar); }",
             "double tangential(double, double, double /*cn*/) const { return 0.0; }",
             "Eq. 11: no tangential damping C_t"),
    Mutation("normal-damping-stiffness", "src/pdlee/dem/hertz_normal.hpp",
             "return 2.0 * Estar * contact_radius(delta);",
             "return Estar * contact_radius(delta);",
             "Eq. 10: the normal damping from S_n = E* a instead of 2 E* a"),
    Mutation("nk-averaging-dropped", "src/pdlee/dem/pd_contact.cpp",
             "1.0 / (per_sphere_average_ ? per_sphere[s] : per_particle[i])",
             "1.0",
             "Eq. 10-11: the 1/N_k averaging left out (every pair at full force)"),
    # --- pictures: render/render.cpp, the images observer and their loader checks ----------------
    Mutation("render-bar-upside-down", "src/pdlee/render/render.cpp",
             "colormap(q.colormap, (by1 - (row + 0.5)) / (by1 - by0), r, g, b);",
             "colormap(q.colormap, (row + 0.5 - by0) / (by1 - by0), r, g, b);",
             "the colour bar drawn upside down (its labels no longer match its colours)"),
    Mutation("render-viridis-neighbour", "src/pdlee/render/render.cpp",
             "r = kViridis[k][0] * (1 - w) + kViridis[k + 1][0] * w;",
             "r = kViridis[k + 1][0] * (1 - w) + kViridis[k][0] * w;",
             "viridis interpolated the wrong way between table entries (red channel)"),
    Mutation("render-magnitude-not-from-0", "src/pdlee/render/render.cpp",
             "R.lo = q.vmin ? *q.vmin : (R.any ? std::min(lo, 0.0) : 0.0);",
             "R.lo = q.vmin ? *q.vmin : (R.any ? lo : 0.0);",
             "a non-negative quantity's colours (von Mises) start at its smallest value, not 0"),
    Mutation("render-montage-range-first-panel", "src/pdlee/render/render.cpp",
             "for (const auto& q : qs)\n    for (size_t i = 0; i < q.positions.size(); ++i)\n      if (shown(q, i)) {",
             "for (const auto& q : {qs[0]})\n    for (size_t i = 0; i < q.positions.size(); ++i)\n      if (shown(q, i)) {",
             "a montage's colour range from its first panel only, not all panels"),
    Mutation("render-arrow-screen-y", "src/pdlee/render/render.cpp",
             "dv = -dot(v, B.upv) / speed;",
             "dv = dot(v, B.upv) / speed;",
             "the velocity arrow mirrored top to bottom (screen y runs down)"),
    Mutation("render-arrow-line-of-sight", "src/pdlee/render/render.cpp",
             "if (inplane < 0.25) {",
             "if (inplane < 0.0) {",
             "a grain moving along the line of sight drawn as a degenerate arrow, not a dot or cross mark"),
    Mutation("load-at-equal-times", "src/pdlee/scenario/load.cpp",
             "if (!(is.at[k] > is.at[k - 1]))",
             "if (is.at[k] < is.at[k - 1])",
             "a time sequence may give a time twice"),
    Mutation("load-section-edge-on-view", "src/pdlee/scenario/load.cpp",
             "if (const double c = sees(is.view); c < 0.2) {",
             "if (const double c = sees(is.view); c < -0.2) {",
             "a view edge-on to the section plane accepted (the cut face not seen)"),
    Mutation("observer-montage-early", "src/pdlee/solver/observers/images.cpp",
             "if (panels_[k].size() >= std::max<size_t>(1, im.at.size())) write(run, k);",
             "if (panels_[k].size() >= 1) write(run, k);",
             "a time sequence's montage written at its first time, before its other panels are captured"),
    # The paper's metrics (docs/model.md, "The paper's metrics"): every-step peaks, free displacement,
    # mass conventions, detached fragments, crater depth; --set key[i].sub.
    Mutation("virial-counts-breaking-bonds", "src/pdlee/pd/bond_tiles.cpp",
             "const auto keep = static_cast<__mmask8>(m & ~brk);",
             "const auto keep = static_cast<__mmask8>(m);",
             "the kernel's step virial counts the bonds breaking this step (LAMMPS rule: they act, then break)"),
    Mutation("virial-partners-dropped", "src/pdlee/pd/bond_tiles.cpp",
             "store_j(keep, col, en, idx, _mm512_add_pd(load_j(keep, col, en, idx), t[k]));",
             "(void)col;",
             "the kernel's step virial left out at the bonds' partner ends"),
    Mutation("virial-not-cleared", "src/pdlee/solver/simulation.cpp",
             "s6[c * n + i] = 0.0;",
             "(void)0;",
             "the step virial sums are not cleared: they add up over the steps"),
    Mutation("peaks-only-at-rows", "src/pdlee/solver/run.cpp",
             "run.sampler.step();",
             "",
             "the run loop does not hand every step's peaks to the sampler: peaks only at the rows"),
    Mutation("free-mean-with-clamped", "src/pdlee/solver/observers/observer.cpp",
             "for (uint32_t i : sim.clamped()) constrained_[i] = 1;",
             "",
             "mean_displacement_free counts the clamped particles"),
    Mutation("average-over-whole-run", "src/pdlee/solver/observers/observer.cpp",
             "window_start_((1 - sim.scenario().average_window) * sim.scenario().time.end)",
             "window_start_(0.0)",
             "mean_displacement_free_average over the whole run, not metrics.average_window"),
    Mutation("sphere-mass-is-cell", "src/pdlee/analysis/metrics.cpp",
             "sc.mass_convention == MassConvention::Sphere ? std::numbers::pi / 6.0 : 1.0;",
             "sc.mass_convention == MassConvention::Sphere ? 1.0 : 1.0;",
             "metrics.mass: sphere without Table 3's pi/6"),
    Mutation("detached-smallest-is-body", "src/pdlee/analysis/metrics.cpp",
             "if (size[r] > size[big]) big = r;",
             "if (size[r] > 0 && size[r] < size[big]) big = r;",
             "without anchors the smallest component is taken for the body"),
    Mutation("detached-anchors-ignored", "src/pdlee/analysis/metrics.cpp",
             "if (!anchor.empty() && anchor[i]) body[r] = 1, anchored = true;",
             "",
             "the clamped particles do not mark the body: the largest piece is the body"),
    Mutation("detached-never-recounted", "src/pdlee/solver/observers/observer.cpp",
             "if (s.broken_bonds != detached_broken_) {",
             "if (detached_broken_ == UINT64_MAX) {",
             "the fragments are counted once, at the first row"),
    Mutation("crater-without-half-cell", "src/pdlee/analysis/metrics.cpp",
             "return deepest + 0.5 * b.spacing;",
             "return deepest;",
             "crater depth to the deepest particle's centre, not the bottom of its cell"),
    Mutation("crater-not-connected", "src/pdlee/analysis/metrics.cpp",
             "if (!seen[j] && damage[j] > threshold) {",
             "if (!seen[j]) {",
             "the crater spreads through undamaged particles"),
    Mutation("set-bracket-index-joined", "src/pdlee/scenario/load.cpp",
             "parts.push_back(idx);",
             "parts.back() += idx;",
             "--set key[i].sub: the index glued to the key instead of its own path part"),
    # --- the plastic law on the tiles (its set per bond slot) ---------------------------------------
    Mutation("plastic-set-unrounded", "src/pdlee/pd/bond_law.hpp",
             "select(moves, round_to_float(to), sp)",
             "select(moves, to, sp)",
             "PlasticBond::yield: the bond acts with a set the float slot does not hold"),
    Mutation("tile-plastic-set-not-kept", "src/pdlee/pd/bond_tiles.cpp",
             "_mm256_mask_storeu_ps(c.plastic + kTile * e, moved,",
             "_mm256_mask_storeu_ps(c.plastic + kTile * e, 0,",
             "tiled kernel: the set moves but is not stored (unloading returns the plastic work)"),
    Mutation("tile-plastic-set-unflagged", "src/pdlee/pd/bond_tiles.cpp",
             "b.tiles.entry[e].flags |= TileEntry::kHasSet;",
             "(void)0;",
             "tiled kernel: a moved set not flagged, so the next step reads its entry's sets as 0"),
    Mutation("tile-plastic-work-owner-only", "src/pdlee/pd/bond_tiles.cpp",
             "store_j(moved, c.pw, en, idx, _mm512_add_pd(load_j(moved, c.pw, en, idx), h));",
             "store_j(moved, c.pw, en, idx, load_j(moved, c.pw, en, idx));",
             "tiled kernel: the plastic work booked at the owning end only (half of it lost)"),
    Mutation("tile-plastic-breaks-on-total-stretch", "src/pdlee/pd/bond_tiles.cpp",
             "brk = m & Law::breaks(Lanes(sa), Lanes(sc));",
             "brk = m & Law::breaks(Lanes(s), Lanes(sc));",
             "tiled kernel: a plastic bond fails on its total stretch, not its elastic s - s_p"),
    Mutation("tile-plastic-approximate-root", "src/pdlee/pd/bond_tiles.cpp",
             "r = _mm512_sqrt_pd(_mm512_fmadd_pd(dx, dx, _mm512_fmadd_pd(dy, dy, _mm512_mul_pd(dz, dz))));",
             "r = _mm512_mul_pd(d2, y);",
             "tiled kernel: yields near s_yc decided on the rsqrt14 stretch (the set not the rows' bits)"),
    Mutation("tile-observe-plastic-set-sign", "src/pdlee/pd/bond_tiles.cpp",
             "sa = Lanes(s) - Lanes(_mm512_cvtps_pd(_mm256_loadu_ps(c.plastic + kTile * e)));",
             "sa = Lanes(s) + Lanes(_mm512_cvtps_pd(_mm256_loadu_ps(c.plastic + kTile * e)));",
             "tiled observers: the set added to the stretch, not subtracted"),
    Mutation("tile-plastic-break-keeps-row-set", "src/pdlee/pd/bond_tiles.cpp",
             "b.bond_plastic[b.find_bond(i, q)] = b.bond_plastic[b.find_bond(j, rq)] = 0.0f;",
             "(void)rq;",
             "tiled kernel: a bond broken after the rows were written back keeps its set there"),
    Mutation("rows-plastic-break-keeps-set", "src/pdlee/pd/kernels.cpp",
             "plastic[k] = 0;",
             "(void)0;",
             "row kernel: a broken bond keeps its set (the tiles' rule differs)"),
    Mutation("plastic-set-stale-rows", "src/pdlee/pd/bond_tiles.cpp",
             "if (tiles.holds_plastic()) bond_plastic = plastic_set(*this);",
             "(void)0;",
             "invalidate_tiles: the tiles' set dropped, the stale rows taken up again"),
    # --- contact.restitution_of: grain and the emergent restitution report ------------------------
    Mutation("grain-damping-pair-rate", "src/pdlee/dem/pd_contact.cpp",
             "pp, t.delta, t.n, key, dt, next, grain_restitution_),",
             "pp, t.delta, t.n, key, dt, next, false),",
             "grain reading: the pairs damped on their own overlap rates as well as the grain's dashpot"),
    Mutation("grain-dashpot-pair-stiffness", "src/pdlee/dem/pd_contact.cpp",
             "std::min(S_rigid[s], 1.5 * F[s] / depth[s])", "S_rigid[s]",
             "grain reading: the dashpot's stiffness the pairs' alone, not the whole contact's (the give left out)"),
    Mutation("grain-dashpot-reaction-dropped", "src/pdlee/dem/pd_contact.cpp",
             "b.f[2][i] += b.mass[i] * a.z;", "b.f[2][i] += 0;",
             "grain reading: the dashpot's reaction on the body lost along z (momentum not conserved)"),
    Mutation("grain-dashpot-work-unbooked", "src/pdlee/dem/pd_contact.cpp",
             "power += dot(f, spheres[s].v - v_body);", "power += 0;",
             "grain reading: the dashpot's work left out of the dissipated energy"),
    Mutation("grain-dashpot-unclipped", "src/pdlee/dem/pd_contact.cpp",
             "if (law.clip_attraction) fd = std::max(fd, -F[s]);", "if (false) fd = std::max(fd, -F[s]);",
             "grain reading: the dashpot pulls the grain back past zero total force (beta is the clipped one)"),
    Mutation("rebound-v-in-initial", "src/pdlee/analysis/impactors.cpp",
             "tr.v_in = tr.v_free;", "tr.v_in = tr.v0 + Vec3{0, 0, -0.1};",
             "emergent restitution: v_in not the velocity just before the first contact"),
    Mutation("rebound-normal-flight-line", "src/pdlee/analysis/impactors.cpp",
             ": pn > 0              ? (-1.0 / pn) * t.first_normal_impulse",
             ": pn < 0              ? (-1.0 / pn) * t.first_normal_impulse",
             "emergent restitution: the line of flight instead of the mean contact normal"),
    Mutation("rebound-in-contact-reported", "src/pdlee/analysis/impactors.cpp",
             "if (t.touching) {", "if (false) {",
             "emergent restitution: a grain still in contact reported as rebounded"),
    Mutation("rebound-tangential-unsigned", "src/pdlee/analysis/impactors.cpp",
             "r.e_t = dot(t.v_out, vt_in) / (vt * vt);", "r.e_t = norm(t.v_out - vn_out * r.normal) / vt + 0.01;",
             "emergent restitution: e_t not the tangential velocity ratio"),
    # --- absorbing boundaries and include files (issue 15) ------------------------------------------
    Mutation("sponge-not-applied", "src/pdlee/solver/simulation.cpp",
             "      b.v[d][i] *= f;",
             "      b.v[d][i] *= 1.0;",
             "absorbing layer: the velocity is not damped (the pulse comes back whole)"),
    Mutation("sponge-energy-unbooked", "src/pdlee/solver/simulation.cpp",
             "  absorbed_energy_ += absorbed;",
             "  absorbed_energy_ += 0.0;",
             "absorbing layer: the kinetic energy it takes out is not booked (the balance breaks)"),
    Mutation("sponge-ramp-flat", "src/pdlee/solver/simulation.cpp",
             "/ bc.thickness * w * w);",
             "/ bc.thickness);",
             "absorbing layer: a uniform rate instead of the quadratic ramp (its edge reflects)"),
    Mutation("sponge-factor-stale", "src/pdlee/solver/simulation.cpp",
             "if (ns > 0 && dt != sponge_dt_) {",
             "if (ns > 0 && sponge_dt_ < 0) {",
             "absorbing layer: the factors exp(-c dt) of the first step kept when the step changes"),
    Mutation("include-base-wins", "src/pdlee/scenario/load.cpp",
             "? merge_under(b->second, t->second) : t->second);",
             "? merge_under(b->second, t->second) : b->second);",
             "include: the included file's value wins over the scenario's"),
    # --- the records after each impact (section 5.5, summary.json impacts) ---------------------------
    Mutation("impact-record-no-row", "src/pdlee/solver/run.cpp",
             "run.last_step || run.stop || wanted)",
             "run.last_step || run.stop)",
             "impact records: no row at the next grain's first contact (the record waits for a later row)"),
    Mutation("impact-record-order-by-index", "src/pdlee/analysis/impact_records.cpp",
             "r.impactor = order_[records_.size()];",
             "r.impactor = records_.size();",
             "impact records: the grains in list order, not in the order they first touched"),
    Mutation("impact-record-peaks-cumulative", "src/pdlee/analysis/impact_records.cpp",
             "  peak_force_ = peak_von_mises_ = peak_contact_ = 0;",
             "  // (the peaks kept)",
             "impact records: the every-step peaks are the run's so far, not those since the last record"),
    Mutation("impact-record-touch-any", "src/pdlee/analysis/impact_records.cpp",
             "if (!touched_[k] && states[k].pd_contacts > 0) {",
             "if (!touched_[k] && states[k].pd_contacts >= 0) {",
             "impact records: every grain counts as touching from the first step"),
    # --- impactors[].aim at a point of any target, and the erosion ratio (section 3.2) -------------
    Mutation("aim-direction-default-y", "src/pdlee/dem/aim.cpp",
             "std::abs(n.x) < 0.9 ? Vec3{1, 0, 0} : Vec3{0, 1, 0}",
             "std::abs(n.x) < 0.9 ? Vec3{0, 1, 0} : Vec3{0, 1, 0}",
             "aim.direction's default not the documented one (+y on a face normal to z)"),
    Mutation("aim-direction-unprojected", "src/pdlee/scenario/load.cpp",
             "aim.direction = normalized(along);", "aim.direction = dir;",
             "aim.direction taken as given, not projected onto the surface (the flight angle is off)"),
    Mutation("aim-point-not-moved-onto-face", "src/pdlee/scenario/load.cpp",
             "aim.point = face->point;", "aim.point = p;",
             "aim.point near a face (within 1% dx) kept off it instead of moved onto it"),
    Mutation("aim-edge-not-refused", "src/pdlee/scenario/load.cpp",
             "if (faces.size() > 1)", "if (faces.size() > 3)",
             "an aim point on an edge taken on one of the faces, silently"),
    Mutation("aim-face-extent-unchecked", "src/pdlee/geometry/shapes.cpp",
             "if (b != a && (p[b] < s.min[b] - tol || p[b] > s.max[b] + tol)) within = false;",
             "(void)b;",
             "a point on the plane of a box face but beyond the box taken as on the face"),
    Mutation("aim-gap-along-flight", "src/pdlee/dem/aim.cpp",
             "(a.gap / std::sin(a.angle) + a.speed * a.launch_time) * d",
             "(a.gap + a.speed * a.launch_time) * d",
             "aim.gap measured along the flight instead of along the normal (first contact early when oblique)"),
    Mutation("aim-launch-time-dropped", "src/pdlee/dem/aim.cpp",
             "(a.gap / std::sin(a.angle) + a.speed * a.launch_time) * d",
             "(a.gap / std::sin(a.angle)) * d",
             "aim.launch_time ignored (first contact at gap / (v sin angle) whatever the launch time)"),
    Mutation("erosion-ratio-last-grain", "src/pdlee/analysis/metrics.cpp",
             "grains += sp.mass;", "grains = sp.mass;",
             "erosion_ratio over the last grain's mass instead of all the grains'"),
    # --- time.stop_when: settled and the attached particles' metrics (docs/model.md) -------------
    Mutation("settle-grain-gap-ignored", "src/pdlee/solver/observers/settle.cpp",
             "if (c.gap < clearance_ || c.closing > 0) return false;",
             "if (c.closing > 0) return false;",
             "settle: a grain leaving the surface counts as clear while it still touches it"),
    Mutation("settle-grain-closing-ignored", "src/pdlee/solver/observers/settle.cpp",
             "if (c.gap < clearance_ || c.closing > 0) return false;",
             "if (c.gap < clearance_) return false;",
             "settle: a grain still flying in counts as clear"),
    Mutation("settle-debris-counts", "src/pdlee/solver/observers/settle.cpp",
             "laminate = now - base_;",
             "laminate = pending_;",
             "settle: the bonds breaking inside detached fragments hold the stop back"),
    Mutation("settle-laminate-unseen", "src/pdlee/solver/observers/settle.cpp",
             "laminate = now - base_;",
             "laminate = 0;",
             "settle: once the grains are clear the laminate's own breaks are not counted"),
    Mutation("settle-half-window", "src/pdlee/solver/observers/settle.cpp",
             "const double from = t - window_ * (1 - 1e-12);",
             "const double from = t - 0.5 * window_;",
             "settle: the breaks counted over half the window"),
    Mutation("settle-energy-unchecked", "src/pdlee/solver/observers/settle.cpp",
             "if (ke > fraction_ * peak) return false;",
             "(void)peak;",
             "settle: the attached body's kinetic energy is not checked"),
    Mutation("settle-peak-not-rows", "src/pdlee/solver/observers/settle.cpp",
             "const double peak = std::max(sampler.peak_kinetic_energy_attached(), ke);",
             "const double peak = ke;",
             "settle: the energy compared with itself, not with its peak at the rows"),
    Mutation("settle-before-a-window", "src/pdlee/solver/observers/settle.cpp",
             "if (t < window_ * (1 - 1e-12)) return false;",
             "",
             "settle: a run may settle before one window has passed"),
    Mutation("settle-stop-ignored", "src/pdlee/solver/run.cpp",
             "run.last_step = at_end || settled;",
             "run.last_step = at_end;",
             "time.stop_when: settled has no effect on the run"),
    Mutation("settle-average-of-time-end", "src/pdlee/solver/observers/observer.cpp",
             "(run_integral_.back() - at_t0) / (T - t0)",
             "(run_integral_.back() - at_t0) / T",
             "stop_when: settled: mean_displacement_free_average divided by the whole run, not the window"),
    Mutation("attached-keeps-debris", "src/pdlee/solver/observers/observer.cpp",
             "in_body[i] = in_body[i] && !constrained_[i] && damage[i] <= threshold_;",
             "in_body[i] = !constrained_[i] && damage[i] <= threshold_;",
             "mean_displacement_attached counts the detached fragments"),
    Mutation("projected-per-particle", "src/pdlee/analysis/metrics.cpp",
             "const double k = f == UINT32_MAX ? 0.0 : ahead / p[4 * f + 3];",
             "const double k = f == UINT32_MAX ? 0.0 : ahead / b.mass[i];",
             "mean_displacement_free_projected: the fragment's momentum over one particle's mass, not the fragment's"),
    Mutation("attached-keeps-clamped", "src/pdlee/solver/observers/observer.cpp",
             "in_body[i] = in_body[i] && !constrained_[i] && damage[i] <= threshold_;",
             "in_body[i] = in_body[i] && damage[i] <= threshold_;",
             "mean_displacement_attached counts the clamped particles"),
    Mutation("attached-keeps-removed", "src/pdlee/solver/observers/observer.cpp",
             "in_body[i] = in_body[i] && !constrained_[i] && damage[i] <= threshold_;",
             "in_body[i] = in_body[i] && !constrained_[i];",
             "mean_displacement_attached (and the settle watch) count a removed particle hanging on by a bond"),
    Mutation("overlap-reach-without-particle", "src/pdlee/solver/simulation.cpp",
             "const double reach = sp[k].radius + rp;", "const double reach = sp[k].radius;",
             "the start-up check measures the overlap to the particle centres, not to the contact's reach"),
    Mutation("overlap-target-unchecked", "src/pdlee/solver/simulation.cpp",
             "if (deepest > 0) refuse(", "if (deepest > 1) refuse(",
             "a grain starting inside the target is not refused"),
    Mutation("overlap-grains-unchecked", "src/pdlee/solver/simulation.cpp",
             'if (o > 0) refuse(k, fmt::format("impactor {}", j), o);',
             'if (o > 1) refuse(k, fmt::format("impactor {}", j), o);',
             "two grains starting inside each other are not refused"),
    Mutation("overlap-wall-unchecked", "src/pdlee/solver/simulation.cpp",
             'if (o > 0) refuse(k, fmt::format("wall {}", w), o);',
             'if (o > 1) refuse(k, fmt::format("wall {}", w), o);',
             "a grain starting inside a wall is not refused"),
    Mutation("layer-empty-accepted", "src/pdlee/pd/build.cpp",
             "if (count[l] == 0)", "if (count[l] == 0 && false)",
             "a layer with no particle at the spacing is silently dropped"),
    Mutation("study-reuse-any-run", "src/pdlee/study/study.cpp",
             "if (!holds_run_of(src, cs.resolved, &wall)) continue;",
             "if (!holds_run_of(src, cs.resolved, &wall) && false) continue;",
             "a study copies a run of another scenario from a study beside it"),
    Mutation("study-cores-never-handed", "src/pdlee/study/study.cpp",
             "if (want <= threads_[pid]) continue;", "continue;",
             "the last cases of a study keep one core while the others idle"),
    Mutation("thread-request-ignored", "src/pdlee/solver/run.cpp",
             "n != omp_get_max_threads()) omp_set_num_threads(n);",
             "n != omp_get_max_threads()) (void)n;",
             "a run asked for more threads mid-run keeps its count"),
    Mutation("sigterm-unhandled", "src/pdlee/solver/run.cpp",
             "std::signal(SIGTERM, pdlee_on_sigint);", "std::signal(SIGTERM, SIG_DFL);",
             "SIGTERM kills a run without its summary and complete files"),
    # checkpoints and --resume (issue 17)
    Mutation("ckpt-grain-history-lost", "src/pdlee/dem/pd_contact.cpp",
             "a(history_, stored_,", "a(stored_,",
             "a checkpoint forgets the grains' tangential springs: a resumed grain slides differently"),
    Mutation("ckpt-contact-list-lost", "src/pdlee/pd/contact.cpp",
             "a(u_at_build_, drift_,", "a(drift_,",
             "a checkpoint forgets the contact list's build displacements: a resumed run rebuilds at other steps"),
    Mutation("ckpt-forces-lost", "src/pdlee/solver/simulation.cpp",
             "for (int d = 0; d < 3; ++d) a(b.u[d], b.v[d], b.f[d]);",
             "for (int d = 0; d < 3; ++d) a(b.u[d], b.v[d]);",
             "a checkpoint forgets the forces the first half kick of the next step uses"),
    Mutation("ckpt-sampler-peaks-lost", "src/pdlee/solver/observers/observer.cpp",
             "a(last_, peak_force_, peak_von_mises_, peak_contact_force_,", "a(last_,",
             "a checkpoint forgets the run's peaks so far: a resumed run reports the peaks since the resume"),
    Mutation("ckpt-timeseries-not-cut", "src/pdlee/io/checkpoint.cpp",
             "fs::resize_file(path, size, ec);", "ec.clear();",
             "a resumed run appends after the rows the interrupted run wrote past its checkpoint"),
    Mutation("ckpt-crc-unchecked", "src/pdlee/io/checkpoint.cpp",
             "if (crc(out.payload) != body_crc)", "if (false && crc(out.payload) != body_crc)",
             "a damaged checkpoint is read as if whole"),
    Mutation("ckpt-stop-row-first", "src/pdlee/solver/run.cpp",
             "const bool row = clock.due(run.sim) || run.last_step || wanted || run.failed;",
             "const bool row = clock.due(run.sim) || run.last_step || wanted || run.failed || "
             "g_stop_requested.load();",
             "the stop's row is taken before the checkpoint: the resumed run has a row the uninterrupted one has not"),
    Mutation("ckpt-not-on-signal", "src/pdlee/solver/run.cpp",
             "if (!(stop || by_steps || by_time)) return;", "if (!(by_steps || by_time)) return;",
             "SIGTERM leaves no checkpoint: the work since the last periodic one is lost"),
    Mutation("guard-energy-off", "src/pdlee/solver/run.cpp",
             "if (tol > 0 && gain > tol * b.scale && gain > b.floor)", "if (false)",
             "an unstable run's energy gain goes unnoticed: garbage reported as completed"),
    Mutation("guard-motion-off", "src/pdlee/solver/run.cpp",
             "if (!(moved <= bound))", "if (false)",
             "a blown-up step goes unnoticed when the energy guard is off"),
    Mutation("dir-old-snapshots-kept", "src/pdlee/solver/run.cpp",
             "for (const char* d : kOutputDirs) fs::remove_all(dir + \"/\" + d, ec);", "",
             "a rerun into a folder keeps the earlier run's snapshots and checkpoints beside its own"),
    Mutation("preflight-memory-ignored", "src/pdlee/solver/run.cpp",
             "if (pre.available_bytes > 0 && pre.memory_bytes > pre.available_bytes && !opt.yes)",
             "if (false)",
             "a run that cannot fit in memory starts, and dies in the build"),
]


def sh(cmd, cwd, log=None, timeout=None):
    """Runs cmd; returns (exit code, output). Output also appended to log when given."""
    try:
        p = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True, timeout=timeout)
        out, rc = p.stdout + p.stderr, p.returncode
    except subprocess.TimeoutExpired as e:
        out, rc = (e.stdout or b"").decode(errors="replace") + "\n[timed out]", 124
    if log:
        with open(log, "a") as f:
            f.write(f"$ {' '.join(cmd)}\n{out}\n")
    return rc, out


def pattern(text):
    """The regular expression of an exact text in which any run of white space matches any other."""
    return re.compile(r"\s+".join(re.escape(t) for t in text.split()))


def locate(text, m):
    """(start, end) of m.find in text, or None and a 'not applicable' reason."""
    start = 0
    if m.within:
        hits = [h.start() for h in pattern(m.within).finditer(text)]
        if len(hits) != 1:
            return None, f"not applicable: anchor {'not found' if not hits else f'ambiguous ({len(hits)} places)'}"
        start = hits[0]
    hits = list(pattern(m.find).finditer(text, start))
    if len(hits) != 1:
        return None, f"not applicable: pattern {'not found' if not hits else f'ambiguous ({len(hits)} places)'}"
    return hits[0].span(), None


def tree_files():
    out = subprocess.run(["git", "ls-files", "-z", "--cached", "--others", "--exclude-standard"], cwd=REPO,
                         capture_output=True, check=True).stdout
    return sorted(f for f in out.decode().split("\0") if f and os.path.isfile(os.path.join(REPO, f)))


def sync(src):
    """Mirrors the checkout's files into src; unchanged files keep their time stamps. Returns count copied."""
    files = tree_files()
    keep = set(files)
    copied = 0
    for rel in files:
        a, b = os.path.join(REPO, rel), os.path.join(src, rel)
        with open(a, "rb") as f:
            data = f.read()
        if os.path.isfile(b):
            with open(b, "rb") as f:
                if f.read() == data:
                    continue
        os.makedirs(os.path.dirname(b), exist_ok=True)
        with open(b, "wb") as f:  # (a fresh time stamp: newer than anything built from an older copy)
            f.write(data)
        shutil.copymode(a, b)
        copied += 1
    for root, _, names in os.walk(src):
        for name in names:
            rel = os.path.relpath(os.path.join(root, name), src)
            if rel not in keep:
                os.remove(os.path.join(root, name))
    return copied


def failing_tests(ctest_output):
    """Names of the tests ctest lists as failed."""
    names = []
    tail = ctest_output.split("The following tests FAILED:")
    if len(tail) > 1:
        for line in tail[1].splitlines():
            mt = re.match(r"\s*\d+\s+-\s+(\S+)", line)
            if mt:
                names.append(mt.group(1))
    return names


def build_and_test(scratch, jobs, keep_going, test_timeout, log):
    """(build ok, tests ok, failing test names, build output tail)."""
    src, build = os.path.join(scratch, "src"), os.path.join(scratch, "build")
    if not os.path.isfile(os.path.join(build, "CMakeCache.txt")):
        rc, out = sh(["cmake", "-S", src, "-B", build, "-DCMAKE_BUILD_TYPE=Release", "-DPDLEE_BUILD_BENCH=OFF",
                      "-DPDLEE_WERROR=OFF"], scratch, log)
        if rc != 0:
            return False, False, [], out[-3000:]
    rc, out = sh(["cmake", "--build", build, f"-j{jobs}"], scratch, log)
    if rc != 0:
        return False, False, [], out[-3000:]
    cmd = ["ctest", f"-j{jobs}", "--timeout", str(test_timeout), "--output-on-failure"]
    if not keep_going:
        cmd.append("--stop-on-failure")
    rc, out = sh(cmd, build, log)
    if rc == 0:
        return True, True, [], ""
    names = failing_tests(out)
    return True, False, names or ["(ctest failed: see the log)"], ""


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--list", action="store_true", help="list the mutations (and whether each applies) and exit")
    ap.add_argument("--only", default="", help="comma-separated mutation ids")
    ap.add_argument("--keep-going", action="store_true",
                    help="run the whole suite per mutation, naming every catching test")
    ap.add_argument("--jobs", type=int, default=2, help="build and ctest parallelism (default 2)")
    ap.add_argument("--scratch", default="/tmp/pdlee_mutation",
                    help="scratch folder: src/ copy, build/ (default %(default)s)")
    ap.add_argument("--report", default="", help="JSON report path (default SCRATCH/report.json)")
    ap.add_argument("--test-timeout", type=int, default=300, help="per-test timeout in seconds (default 300)")
    args = ap.parse_args()

    ids = [m.id for m in MUTATIONS]
    assert len(set(ids)) == len(ids), "duplicate mutation ids"
    selected = MUTATIONS
    if args.only:
        wanted = [w.strip() for w in args.only.split(",") if w.strip()]
        unknown = [w for w in wanted if w not in ids]
        if unknown:
            sys.exit(f"unknown mutation id(s): {', '.join(unknown)} (see --list)")
        selected = [m for m in MUTATIONS if m.id in wanted]

    def applicability(m):
        path = os.path.join(REPO, m.file)
        if not os.path.isfile(path):
            return "not applicable: file not found"
        with open(path) as f:
            return locate(f.read(), m)[1]

    if args.list:
        for m in selected:
            why = applicability(m)
            print(f"{m.id:30} {m.file:40} {why or 'applies'}\n{'':30} {m.defect}")
        return 0

    scratch = os.path.abspath(args.scratch)
    if os.path.realpath(scratch).startswith(os.path.realpath(REPO) + os.sep):
        sys.exit("the scratch folder must lie outside the checkout")
    src = os.path.join(scratch, "src")
    os.makedirs(src, exist_ok=True)
    log = os.path.join(scratch, "audit.log")
    open(log, "w").close()
    report_path = args.report or os.path.join(scratch, "report.json")
    t_start = time.monotonic()
    head = subprocess.run(["git", "rev-parse", "HEAD"], cwd=REPO, capture_output=True, text=True).stdout.strip()
    status = subprocess.run(["git", "status", "--porcelain"], cwd=REPO, capture_output=True, text=True).stdout
    dirty = bool(status.strip())

    copied = sync(src)
    print(f"scratch tree {src}: {copied} files updated; log {log}", flush=True)
    t0 = time.monotonic()
    ok_build, ok_tests, names, tail = build_and_test(scratch, args.jobs, True, args.test_timeout, log)
    if not (ok_build and ok_tests):
        print(f"baseline {'build' if not ok_build else 'tests'} failed: {', '.join(names)}\n{tail}", file=sys.stderr)
        return 2
    print(f"baseline: builds, every test passes ({time.monotonic() - t0:.0f} s)", flush=True)

    results = []
    for m in selected:
        t0 = time.monotonic()
        rec = {"id": m.id, "file": m.file, "defect": m.defect, "find": m.find, "replace": m.replace}
        path = os.path.join(src, m.file)
        with open(path) as f:
            original = f.read()
        pos, why = locate(original, m) if os.path.isfile(path) else (None, "not applicable: file not found")
        if why:
            rec.update(status="not applicable", detail=why, caught_by=[])
        else:
            try:
                with open(path, "w") as f:
                    f.write(original[:pos[0]] + m.replace + original[pos[1]:])
                ok_build, ok_tests, names, tail = build_and_test(scratch, args.jobs, args.keep_going,
                                                                 args.test_timeout, log)
            finally:
                with open(path, "w") as f:  # restored, with a new time stamp: the next build recompiles it
                    f.write(original)
            if not ok_build:
                rec.update(status="caught", detail="the build fails", caught_by=["(build)"], build_output=tail)
            elif not ok_tests:
                rec.update(status="caught", detail=f"{len(names)} failing test(s)", caught_by=names)
            else:
                rec.update(status="survived", detail="every test passes", caught_by=[])
        rec["seconds"] = round(time.monotonic() - t0, 1)
        results.append(rec)
        more = len(rec["caught_by"]) - 4
        shown = ", ".join(rec["caught_by"][:4]) + (f" (+{more})" if more > 0 else "")
        print(f"{m.id:30} {rec['status']:15} {rec['seconds']:6.0f} s  {shown or rec['detail']}", flush=True)

    bad = [r for r in results if r["status"] != "caught"]
    print(f"\n{'mutation':30} {'result':15} caught by")
    for r in results:
        print(f"{r['id']:30} {r['status']:15} {', '.join(r['caught_by']) or r['detail']}")
    print(f"\n{len(results) - len(bad)} of {len(results)} caught; {len(bad)} survived or not applicable "
          f"({time.monotonic() - t_start:.0f} s in all)")
    report = {"date": datetime.datetime.now().isoformat(timespec="seconds"), "head": head, "dirty_tree": dirty,
              "keep_going": args.keep_going, "jobs": args.jobs, "seconds": round(time.monotonic() - t_start, 1),
              "caught": len(results) - len(bad), "total": len(results), "mutations": results}
    os.makedirs(os.path.dirname(os.path.abspath(report_path)), exist_ok=True)
    with open(report_path, "w") as f:
        json.dump(report, f, indent=2)
    print(f"report: {report_path}")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
