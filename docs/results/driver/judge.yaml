# The held-out judge (worlds/README.md): the shipped driver, the seed's one-world model and the
# scripted expert (the yardstick) from each building's own spawn and one seeded spawn, 120 s,
# the whole stack as compose.yaml runs it (u reference, the shield, the recovery).
#   wary campaign --config docs/results/driver/judge.yaml --out docs/results/driver/judge
#   python -m wary.bench.driver_table docs/results/driver/judge/results.csv
worlds: [worlds/judge/office.xml, worlds/judge/cafeteria.xml, worlds/judge/corridor.xml,
         worlds/judge/warehouse.xml, worlds/judge/thin.xml]
spawns: 2
models: [models/driver.pt, models/seed-phase2.5.pt]
policies: [expert]
seeds: 0
duration: 120
