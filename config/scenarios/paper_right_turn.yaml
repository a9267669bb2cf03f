# Rousseau & Ha (2013), section 4.2: the mirror image, 120/60 rpm from rest.
name: paper_right_turn
units: rpm
segments:
  - {duration: 20.0, left: 120, right: 60}
