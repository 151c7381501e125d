version: 1
bowl:
  radius: 0.08
  height: 0.07
  radius: 0.09
