# Where the driver was taught and where choices were made: the seed's training world
# (taught), the shipped house and five generated apartments no corpus holds (validation:
# the novelty step was dropped here, before the judge was driven).
#   python -m worlds.generate --seed 0 --count 5 --out data/validation-worlds
#   wary campaign --config docs/results/driver/taught.yaml --out docs/results/driver/taught
worlds: [turtlebot3_world, house, data/validation-worlds/indoor_0.xml, data/validation-worlds/indoor_1.xml,
         data/validation-worlds/indoor_2.xml, data/validation-worlds/indoor_3.xml, data/validation-worlds/indoor_4.xml]
spawns: 2
models: [models/driver.pt, models/seed-phase2.5.pt]
policies: [expert]
seeds: 0
duration: 120
