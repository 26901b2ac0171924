# The lateral bound's envelope (docs/lateral.md): the peak lateral force of a straight
# run into a 10 kN/m face against the run's speed, at the paper's Ts and at 4 ms, both
# plants, without and with the impact brake (controller.in_brake): 7 x 2 x 2 x 2 = 56 jobs.
# tools/sweep/sweep run tools/sweep/examples/lateral.spec --jobs 2
[sweep]
name = lateral
scenario = sim/scenarios/lateral_envelope.ini
plant = ode cvode

[grid]
controller.in_brake = 0 5
run.Ts = 0.02 0.004
reference.speed = 0.01 0.025 0.05 0.075 0.1 0.125 0.15
