# Forward, ramp through zero wheel speed to reverse, back to rest (slip stays finite at 0 rpm).
name: reversal
units: rpm
segments:
  - {duration: 3.0, left: 120, right: 120}
  - {duration: 2.0, left: -60, right: -60, ramp: true}
  - {duration: 3.0, left: -60, right: -60}
  - {duration: 1.0, left: 0, right: 0, ramp: true}
  - {duration: 1.0, left: 0, right: 0}
