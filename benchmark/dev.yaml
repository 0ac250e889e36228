# The benchmark's development split (benchmark/README.md): every setting is chosen here.
# The default structure and mission, and the random structures used while the stack was
# built (seeds 11 to 31, the generator's default settings).
split: dev
defaults: {orbit: ../scenes/random-orbit.yaml, survey: missions/survey.yaml}
structures:
  - {name: test-structure, seed: 1, scene: ../scenes/test-structure.yaml, orbit: ../scenes/test-mission.yaml}
  - {name: r11, seed: 11, random: {}}
  - {name: r12, seed: 12, random: {}}
  - {name: r13, seed: 13, random: {}}
  - {name: r14, seed: 14, random: {}}
  - {name: r15, seed: 15, random: {}}
  - {name: r16, seed: 16, random: {}}
  - {name: r17, seed: 17, random: {}}
  - {name: r18, seed: 18, random: {}}
  - {name: r19, seed: 19, random: {}}
  - {name: r20, seed: 20, random: {}}
  - {name: r21, seed: 21, random: {}}
  - {name: r22, seed: 22, random: {}}
  - {name: r23, seed: 23, random: {}}
  - {name: r24, seed: 24, random: {}}
  - {name: r25, seed: 25, random: {}}
  - {name: r26, seed: 26, random: {}}
  - {name: r27, seed: 27, random: {}}
  - {name: r28, seed: 28, random: {}}
  - {name: r29, seed: 29, random: {}}
  - {name: r30, seed: 30, random: {}}
  - {name: r31, seed: 31, random: {}}
