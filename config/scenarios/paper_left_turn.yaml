# Rousseau & Ha (2013), section 4.1: left wheels 60 rpm, right 120 rpm, from rest.
name: paper_left_turn
units: rpm
segments:
  - {duration: 20.0, left: 60, right: 120}
