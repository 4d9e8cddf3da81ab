$schema: "https://json-schema.org/draft/2020-12/schema"
title: passivewalk study configuration
description: >
  Studies of period-one gaits of the Coleman et al. (2001) 3D walker: a seed gait
  and an optional 2-D grid over two of the 13 non-dimensional parameters.
  Unknown keys and wrong types are errors.  Checks JSON Schema cannot express
  (unknown preset, stop < start, ...) are made by passivewalk.study.load_studies.
type: object
additionalProperties: false
required: [studies]
properties:
  solver:
    $ref: "#/$defs/solver"
  studies:
    type: object
    minProperties: 1
    propertyNames:
      pattern: "^[A-Za-z][A-Za-z0-9_-]*$"
    additionalProperties:
      $ref: "#/$defs/study"
  reproduce:
    description: studies (without grid, unchanged preset) compared with the published gait
    type: array
    items:
      type: string
  figures:
    description: draw a stability map of every grid study and a figure of every basin slice
    type: boolean
  basins:
    description: basin slices of studies' seed gaits
    type: object
    propertyNames:
      pattern: "^[A-Za-z][A-Za-z0-9_-]*$"
    additionalProperties:
      $ref: "#/$defs/basin"

$defs:
  param:
    enum: [alpha, W, R1, R2, Xcm, Ycm, Zcm, Ixx, Iyy, Izz, Ixy, Ixz, Iyz]
  positive:
    type: number
    exclusiveMinimum: 0
  solver:
    description: tolerances (defaults are passivewalk.study.SolverSettings')
    type: object
    additionalProperties: false
    properties:
      rtol: {$ref: "#/$defs/positive"}
      atol: {$ref: "#/$defs/positive"}
      t_max: {$ref: "#/$defs/positive"}
      max_steps: {type: integer, minimum: 1}
      hip_min: {$ref: "#/$defs/positive"}
      ground_tol: {type: number, minimum: 0}
      newton_tol: {$ref: "#/$defs/positive"}
      max_rel_step: {$ref: "#/$defs/positive"}
      min_ds: {$ref: "#/$defs/positive"}
      allow_scuff:
        description: follow gaits past a mid-swing scuff (min_clearance < 0, not stable)
        type: boolean
  axis:
    type: object
    additionalProperties: false
    required: [param, start, stop, count]
    properties:
      param: {$ref: "#/$defs/param"}
      start: {type: number}
      stop: {type: number}
      count: {type: integer, minimum: 1}
  study:
    type: object
    additionalProperties: false
    required: [seed]
    properties:
      description: {type: string}
      seed:
        type: object
        additionalProperties: false
        required: [preset]
        properties:
          preset: {type: string}
          set:
            description: "parameters changed from the preset (NAME: VALUE)"
            type: object
            propertyNames: {$ref: "#/$defs/param"}
            additionalProperties: {type: number}
      grid:
        description: exactly two axes; the first is the spine, the second the columns
        type: array
        minItems: 2
        maxItems: 2
        items: {$ref: "#/$defs/axis"}
      solver:
        $ref: "#/$defs/solver"
  slice_axis:
    type: object
    additionalProperties: false
    required: [coord, start, stop, count]
    properties:
      coord:
        description: a state coordinate of q* (theta_sw is solved from the section)
        enum: [phi, psi, theta_st, dphi, dpsi, dtheta_st, dtheta_sw]
      start: {type: number}
      stop: {type: number}
      count: {type: integer, minimum: 1}
  basin:
    type: object
    additionalProperties: false
    required: [study, a, b]
    properties:
      description: {type: string}
      study: {type: string}
      a: {$ref: "#/$defs/slice_axis"}
      b: {$ref: "#/$defs/slice_axis"}
      n_steps: {type: integer, minimum: 1}
      conv_tol: {$ref: "#/$defs/positive"}
