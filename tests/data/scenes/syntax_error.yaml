version: 1
seed: 0
cup:
  radius: 0.035
   height: 0.1
