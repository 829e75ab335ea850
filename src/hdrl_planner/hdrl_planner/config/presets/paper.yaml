# Preset "paper": Table 4 and Algorithm 1 exactly (the agent defaults of config/default.yaml).
# `hdrl train --preset paper`.  Nothing is overridden.
agent: {}
