# Equal wheel speeds: a straight line, no slip once the robot has accelerated.
name: straight
units: rpm
segments:
  - {duration: 10.0, left: 90, right: 90}
