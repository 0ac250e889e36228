# The benchmark's test split (benchmark/README.md): run only to report. A change measured
# on it is not re-tuned on it. 24 random structures from seeds never run before (5001 to
# 5024) with other generator settings than the development split's, and three hand-written
# structures of other topologies, each with its own orbit.
split: test
defaults: {orbit: ../scenes/random-orbit.yaml, survey: missions/survey.yaml}
structures:
  # 6 objects
  - {name: r5001, seed: 5001, random: {objects: 6}}
  - {name: r5002, seed: 5002, random: {objects: 6}}
  - {name: r5003, seed: 5003, random: {objects: 6}}
  - {name: r5004, seed: 5004, random: {objects: 6}}
  # 14 objects in a larger box
  - {name: r5005, seed: 5005, random: {objects: 14, size: [1.8, 1.8, 1.4]}}
  - {name: r5006, seed: 5006, random: {objects: 14, size: [1.8, 1.8, 1.4]}}
  - {name: r5007, seed: 5007, random: {objects: 14, size: [1.8, 1.8, 1.4]}}
  - {name: r5008, seed: 5008, random: {objects: 14, size: [1.8, 1.8, 1.4]}}
  # valves more often
  - {name: r5009, seed: 5009, random: {objects: 10, classes: [3, 1, 1, 1, 3, 3]}}
  - {name: r5010, seed: 5010, random: {objects: 10, classes: [3, 1, 1, 1, 3, 3]}}
  - {name: r5011, seed: 5011, random: {objects: 10, classes: [3, 1, 1, 1, 3, 3]}}
  - {name: r5012, seed: 5012, random: {objects: 10, classes: [3, 1, 1, 1, 3, 3]}}
  # fittings more often
  - {name: r5013, seed: 5013, random: {objects: 8, classes: [1, 3, 3, 2, 1, 1]}}
  - {name: r5014, seed: 5014, random: {objects: 8, classes: [1, 3, 3, 2, 1, 1]}}
  - {name: r5015, seed: 5015, random: {objects: 8, classes: [1, 3, 3, 2, 1, 1]}}
  - {name: r5016, seed: 5016, random: {objects: 8, classes: [1, 3, 3, 2, 1, 1]}}
  # long pipes
  - {name: r5017, seed: 5017, random: {objects: 12, size: [1.8, 1.8, 1.3], min_pipe: 0.3, max_pipe: 0.6}}
  - {name: r5018, seed: 5018, random: {objects: 12, size: [1.8, 1.8, 1.3], min_pipe: 0.3, max_pipe: 0.6}}
  - {name: r5019, seed: 5019, random: {objects: 12, size: [1.8, 1.8, 1.3], min_pipe: 0.3, max_pipe: 0.6}}
  - {name: r5020, seed: 5020, random: {objects: 12, size: [1.8, 1.8, 1.3], min_pipe: 0.3, max_pipe: 0.6}}
  # short pipes
  - {name: r5021, seed: 5021, random: {objects: 9, min_pipe: 0.08, max_pipe: 0.2}}
  - {name: r5022, seed: 5022, random: {objects: 9, min_pipe: 0.08, max_pipe: 0.2}}
  - {name: r5023, seed: 5023, random: {objects: 9, min_pipe: 0.08, max_pipe: 0.2}}
  - {name: r5024, seed: 5024, random: {objects: 9, min_pipe: 0.08, max_pipe: 0.2}}
  # hand-written
  - {name: valve-manifold, seed: 7001, scene: structures/valve-manifold.yaml, orbit: missions/valve-manifold-orbit.yaml}
  - {name: long-run, seed: 7002, scene: structures/long-run.yaml, orbit: missions/long-run-orbit.yaml}
  - {name: legs, seed: 7003, scene: structures/legs.yaml, orbit: missions/legs-orbit.yaml}
