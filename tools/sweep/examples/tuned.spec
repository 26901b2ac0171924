# The grid of all_variants.spec with the level-2 gains hpfc-tune proposes for the
# simulated loop (K_Tv 10, K_Tp 25) with the bias acceleration (docs/tracking.md): every
# scenario, every variant, both plants complete with them (12 x 2 x 5 x 2 = 240 jobs).
# tools/sweep/sweep run tools/sweep/examples/tuned.spec --jobs 2
[sweep]
name = tuned
scenario = sim/scenarios/approach.ini sim/scenarios/demo_patch.ini sim/scenarios/e1_circle_obstacle.ini sim/scenarios/e2_dynamic.ini sim/scenarios/e3_fast_target.ini sim/scenarios/patch_raster.ini sim/scenarios/sphere_circle.ini sim/scenarios/cylinder_raster.ini sim/scenarios/sphere_spiral.ini sim/scenarios/fillet_raster.ini sim/scenarios/freeform_raster.ini sim/scenarios/lateral_envelope.ini
plant = ode cvode

[fixed]
controller.K_Tv = 10
controller.K_Tp = 25
controller.bias_accel = 1

[grid]
controller.eq = sign tanh quasi-continuous twisting super-twisting
controller.in = pos tanhp
