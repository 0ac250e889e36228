# The benchmark's sensing tracks (benchmark/README.md). Each runs every structure of a split.
tracks:
  clear:                         # the paper's scanner in clear pool water, the orbits
    mission: orbit
  realistic:                     # every sensor effect on, coastal water, the orbits
    mission: orbit
    profile: ../sim/profiles/realistic.yaml
    water: waters/coastal.yaml
  survey:                        # the paper's scanner, lawnmower rows that overlap in part,
    mission: survey              # worse dead reckoning (missions/survey.yaml)
