format: jb-book
root: intro
parts:
  - caption: Chapters
    numbered: true
    chapters:
      - file: chapters/01_lyapunov_h2
      - file: chapters/02_switched_systems
      - file: chapters/03_identification
      - file: chapters/04_cooperative_control
      - file: chapters/05_experiment
      - file: chapters/06_scaling
      - file: chapters/07_beyond
  - caption: For readers and teachers
    chapters:
      - file: theory
      - file: notation
      - file: course
      - file: lab
      - file: teaching
      - file: chapters/90_reproduced
      - file: reference
      - file: references
  - caption: About this book
    chapters:
      - file: performance
      - file: chapters/91_status
