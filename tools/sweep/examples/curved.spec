# The four curved parts of docs/scenarios.md ("Curved parts") on both plants at the
# paper's period and at 4 ms (4 x 2 x 2 = 16 jobs); tests/tools/test_curved.sh holds
# them to its bounds.
# tools/sweep/sweep run tools/sweep/examples/curved.spec --jobs 2
[sweep]
name = curved
scenario = sim/scenarios/cylinder_raster.ini sim/scenarios/sphere_spiral.ini sim/scenarios/fillet_raster.ini sim/scenarios/freeform_raster.ini
plant = ode cvode

[grid]
run.Ts = 0.02 0.004
