# Every scenario of sim/scenarios/ with every commutation variant on both plants: the
# grid a change to the controller or the plants must complete (12 x 2 x 5 x 2 = 240 jobs).
# tools/sweep/sweep run tools/sweep/examples/all_variants.spec --jobs 2
[sweep]
name = all_variants
scenario = sim/scenarios/approach.ini sim/scenarios/demo_patch.ini sim/scenarios/e1_circle_obstacle.ini sim/scenarios/e2_dynamic.ini sim/scenarios/e3_fast_target.ini sim/scenarios/patch_raster.ini sim/scenarios/sphere_circle.ini sim/scenarios/cylinder_raster.ini sim/scenarios/sphere_spiral.ini sim/scenarios/fillet_raster.ini sim/scenarios/freeform_raster.ini sim/scenarios/lateral_envelope.ini
plant = ode cvode

[grid]
controller.eq = sign tanh quasi-continuous twisting super-twisting
controller.in = pos tanhp
