# Opposite wheel speeds: a spin about the centre, all wheels dragged sideways.
name: spin_in_place
units: rpm
segments:
  - {duration: 10.0, left: -60, right: 60}
