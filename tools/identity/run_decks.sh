#!/usr/bin/env bash
# Runs a fixed set of decks (the example, the verification decks shortened, a restart,
# and decks the program must refuse) with the program $BIN into folder $1, so that two
# builds can be compared with tools/identity/compare_runs.sh: a refactoring that must
# not change results is checked by running this before and after it.
#   BIN=target/release/amr bash tools/identity/run_decks.sh /tmp/before
set -u
BIN=$(realpath "${BIN:-target/release/amr}")
OUT=$(realpath -m "$1")
cd "$(dirname "$0")/../.."
mkdir -p "$OUT"
# A deck whose second criterion gives too few bounds (refused with its line), at a path
# that does not depend on the output folder (the message names it).
REGION=${TMPDIR:-/tmp}/amr-identity-region.ron
cat > "$REGION" <<'RON'
(
    title: "criteria",
    geometry: (cells: [16, 16], prob_lo: [0.0, 0.0], prob_hi: [1.0, 1.0]),
    boundaries: (x: (lo: Outflow, hi: Outflow), y: (lo: Outflow, hi: Outflow)),
    amr: (max_grid_size: 8, blocking_factor: 4, regrid_int: 2, max_level: 1,
          criteria: [(name: "ok", criterion: Region(lo: [0.0, 0.0], hi: [0.5, 0.5])),
                     (name: "short", criterion: Any([Region(lo: [0.0], hi: [0.5])]))]),
    time: (final_time: 100.0, max_steps: 5),
    physics: Euler(materials: {"gas": (gamma: 1.4)}),
    initial: Regions(
        background: (material: "gas", density: 1.0, velocity: [0.0, 0.0], pressure: 1.0),
        regions: [],
    ),
    output: (plot_initial: false),
)
RON
SOLID_INFLOW='boundaries.x.lo=Inflow([(time: 0.0, state: (material: "copper", density: 8930.0, velocity: [0.0], pressure: 0.0)), (time: 2e-6, state: (material: "copper", density: 8950.0, velocity: [20.0], pressure: 1e8))])'
EULER_PERTURBED='initial=Perturbed(initial: Regions(background: (material: "gas", density: 1.0, velocity: [0.0], pressure: 1.0), regions: [(shape: HalfSpace(axis: 0, above: 0.5), state: (material: "gas", density: 0.125, velocity: [0.0], pressure: 0.1))]), amplitude: 0.05, seed: 7)'
SOLID_PERTURBED='initial=Perturbed(initial: Regions(background: (material: "copper", density: 8930.0, velocity: [0.0, 0.0], pressure: 0.0), regions: []), amplitude: 1.0, seed: 3)'
run() { name=$1; shift; "$BIN" run "$@" --out "$OUT/$name" --quiet > "$OUT/$name.log" 2>&1; echo "$name exit $?" >> "$OUT/exits.txt"; }
: > "$OUT/exits.txt"
run shock_bubble inputs/examples/shock_bubble.ron
run sod_amr inputs/verification/sod_amr.ron
run inflow_ramp_2d inputs/verification/inflow_ramp_2d.ron
run inflow_restart inputs/verification/inflow_ramp_2d.ron --restart "$OUT/inflow_ramp_2d/chk00040.h5"
run interface_disc_2d inputs/verification/interface_disc_2d.ron time.max_steps=40
run water_air inputs/verification/water_air.ron time.max_steps=100
run isentropic_vortex inputs/verification/isentropic_vortex.ron time.max_steps=20
run henrick inputs/verification/henrick_advection.ron time.max_steps=20
run entropy_wave inputs/verification/entropy_wave.ron time.max_steps=20
run periodic_3d inputs/verification/periodic_amr_3d.ron time.max_steps=10
run uniform_2d inputs/bench/uniform_2d.ron geometry.cells=[128,128] time.max_steps=5
run euler_perturbed inputs/verification/sod.ron "$EULER_PERTURBED" time.max_steps=50
run copper_piston inputs/verification/copper_piston.ron time.max_steps=200
run solid_inflow inputs/verification/copper_piston.ron "$SOLID_INFLOW" time.max_steps=200
run wilkins inputs/verification/wilkins_plate.ron time.max_steps=100
run solid_amr_2d inputs/verification/solid_amr_2d.ron time.max_steps=30
run solid_jc inputs/verification/solid_jc_piston.ron time.max_steps=60
run solid_melt inputs/verification/solid_melt_piston.ron time.max_steps=60
run solid_temperature inputs/verification/solid_temperature_plate.ron time.max_steps=60
run solid_liquid inputs/verification/solid_liquid_pulse.ron time.max_steps=60
run solid_shear_2d inputs/bench/solid_2d.ron geometry.cells=[128,128] time.max_steps=5
run solid_perturbed inputs/bench/solid_2d.ron geometry.cells=[64,64] "$SOLID_PERTURBED" time.max_steps=10
# Refusals: the exact messages (stderr) and exit codes.
bad() { name=$1; shift; "$BIN" run "$@" --out "$OUT/bad_$name" --quiet > /dev/null 2> "$OUT/bad_$name.err"; echo "bad_$name exit $?" >> "$OUT/exits.txt"; }
V=inputs/verification
bad gamma $V/sod.ron physics.materials.gas.gamma=0.5
bad p_inf $V/sod.ron physics.materials.gas.p_inf=-1.0
bad nomat $V/sod.ron 'physics=Euler(materials: {})'
bad field $V/sod_amr.ron 'amr.criteria.0.criterion=Gradient(field: "densty", threshold: 0.1)'
bad physcrit $V/sod_amr.ron 'amr.criteria.0.criterion=Physics(name: "vortex", threshold: 0.1)'
bad region $V/inflow_ramp_2d.ron 'amr.criteria.0.criterion=Region(lo: [0.0], hi: [0.15])'
bad crit_whole $V/sod.ron amr.max_level=1 'amr.criteria=[(name: "c", criterion: Gradient(field: "von_mises", threshold: 0.1))]'
bad solid_field $V/copper_piston.ron 'amr.criteria.0.criterion=Gradient(field: "sound_speed", threshold: 0.1)'
bad solid_crit $V/solid_jc_piston.ron 'amr.criteria.0.criterion=Physics(name: "vortex", threshold: 0.1)'
bad state_mat $V/sod.ron 'initial.background.material="air"'
bad state_p $V/sod.ron 'initial.background.pressure=-1.0'
bad state_pinf $V/water_air.ron 'initial.background.pressure=-1e12'
bad inflow_mat $V/inflow_ramp_2d.ron 'boundaries.x.lo.0.1.state.material="air"'
bad solid_mat $V/copper_piston.ron 'initial.background.material="cu"'
bad solid_p $V/copper_piston.ron 'initial.background.pressure=-1e12'
bad solid_file $V/copper_piston.ron 'physics.material="nonexistent"'
bad vortex_solid $V/isentropic_vortex.ron 'physics=Solid(material: "copper")'
bad vortex_mat $V/isentropic_vortex.ron 'initial.base.material="air"'
bad vortex_pinf $V/isentropic_vortex.ron 'physics.materials.gas.p_inf=0.5'
bad solid_inflow $V/copper_piston.ron 'boundaries.x.lo=Inflow([(time: 0.0, state: (material: "cu", density: 8930.0, velocity: [0.0], pressure: 0.0))])'
bad solid_inflow_p $V/copper_piston.ron 'boundaries.x.lo=Inflow([(time: 0.0, state: (material: "copper", density: 8930.0, velocity: [0.0], pressure: -1e12))])'
bad crit_file "$REGION"
bad crit_file_override "$REGION" time.max_steps=3 amr.n_error_buf=1
bad time_inserted $V/sod.ron time.max_steps=0
