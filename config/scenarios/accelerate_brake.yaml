# Ramp up, cruise, brake hard (step to zero wheel speed), stand still.
name: accelerate_brake
units: rpm
segments:
  - {duration: 2.0, left: 120, right: 120, ramp: true}
  - {duration: 3.0, left: 120, right: 120}
  - {duration: 1.0, left: 0, right: 0}
  - {duration: 2.0, left: 0, right: 0}
