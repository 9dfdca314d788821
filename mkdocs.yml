site_name: polhode
site_description: Spacecraft attitude dynamics and stability
repo_url: ""
docs_dir: docs
site_dir: build/site
strict: true
theme:
  name: mkdocs
nav:
  - Home: index.md
  - Tutorial: tutorial.md
  - Lecture companion: companion.md
  - Conventions: conventions.md
  - Stability report: report.md
  - Scenario files: scenarios.md
  - CCSDS attitude files (AEM): aem.md
  - 3-D viewer: viewer.md
  - Batches, maps and campaigns: batch.md
  - "Worked example: Explorer 1": explorer1.md
  - Models:
      - Mass properties: models/mass.md
      - Attitude kinematics: models/attitude.md
      - Rigid body: models/rigid_body.md
      - Integrators: models/integrators.md
      - Reaction wheels and rotors: models/wheels.md
      - Control moment gyros: models/cmg.md
      - Fuel-ball damper: models/fuel_ball.md
      - Pendulum nutation damper: models/pendulum_damper.md
      - Flexible appendage (hinged panel): models/hinged_panel.md
      - Propellant slosh: models/slosh.md
      - Viscous ring damper: models/ring_damper.md
      - Dampers on a dual spinner's rotor: models/on_rotor.md
      - Torques and gravity gradient: models/torques.md
      - Elliptic orbits and the pitch libration: models/elliptic_orbits.md
      - Your own device (the model interface): models/interface.md
      - Torque-free motion: models/free.md
      - Stability: models/stability.md
  - API reference: api.md
  - Reliability: reliability.md
  - Benchmarks: benchmarks.md
  - Design: design.md
  - Performance notes: performance-notes.md
  - Bibliography: bibliography.md
plugins:
  - search
  - mkdocstrings:
      handlers:
        python:
          paths: [src]
          options:
            docstring_style: numpy
            show_source: false
            show_root_heading: true
            members_order: source
            filters: ["!^_"]
            show_if_no_docstring: false
            heading_level: 2
