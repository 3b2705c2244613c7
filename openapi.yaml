openapi: 3.1.0
info:
  title: veer
  version: 0.1.0
  summary: UAV local obstacle-avoidance planning
  description: |
    veer predicts each obstacle's motion (Kalman filter for steady targets, unscented
    Kalman filter for maneuvering ones), decides which obstacles threaten the global path,
    builds a detour with the avoidance operator and refines it with an improved genetic
    algorithm, and splices it back into the path. The same messages are served over gRPC
    (`proto/veer/v1/planner.proto`, service `veer.v1.Planner`).

    Every plan route is idempotent for a given `planner.seed`: the same request with the
    same seed gives the same answer from any replica, so a client (or a balancer) may retry
    one that was refused (429, 503), cut or timed out. Retry with backoff, and give a seed
    when you do (a plan without one draws its own and returns it as `seed`).

    Errors are RFC 9457 problem documents (`application/problem+json`). Units: metres,
    seconds, m/s; x east, y north.

    Access control is off unless the server is given API tokens (`VEER_API_TOKENS` or
    `--api-tokens-file`). Then every request needs `Authorization: Bearer <token>` or
    `x-api-key: <token>`, except the health endpoints (open by default,
    `--auth-open-health`) and `/metrics` (closed by default, `--auth-open-metrics`);
    without a valid token the answer is 401.
  license:
    name: MIT OR Apache-2.0
servers:
  - url: http://localhost:8080
security:
  - bearer: []
  - apiKey: []
  - {}
paths:
  /v1/plan:
    post:
      operationId: plan
      summary: Plan a detour around new obstacles
      description: |
        Predicts every obstacle, decides which threaten the global path within the safety
        distance, and splices a detour into the path where needed. An infeasible plan is a
        200 answer with `status: infeasible` and a `reason`, never an unsafe path.

        The request's deadline is the server's request timeout. With
        `planner.on_deadline: best_effort` the search stops early enough to answer the best
        safe path found before the deadline; otherwise a passed deadline is a 504.
      requestBody:
        required: true
        content:
          application/json:
            schema:
              $ref: '#/components/schemas/PlanRequest'
      responses:
        '200':
          description: The plan (also when infeasible)
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/PlanResponse'
        '400':
          $ref: '#/components/responses/Malformed'
        '413':
          $ref: '#/components/responses/TooLarge'
        '415':
          $ref: '#/components/responses/UnsupportedMediaType'
        '422':
          $ref: '#/components/responses/Invalid'
        '429':
          $ref: '#/components/responses/Overloaded'
        '503':
          $ref: '#/components/responses/ShuttingDown'
        '504':
          $ref: '#/components/responses/DeadlineExceeded'
        '500':
          $ref: '#/components/responses/Internal'
        '401':
          $ref: '#/components/responses/Unauthenticated'
  /v1/predict:
    post:
      operationId: predict
      summary: Classify and predict obstacle motion
      description: |
        For each obstacle: the motion class used (with the reason), the filter's current
        estimate (state and covariance), and the predicted reference-point position with its
        σ at each requested time.
      requestBody:
        required: true
        content:
          application/json:
            schema:
              $ref: '#/components/schemas/PredictRequest'
      responses:
        '200':
          description: Predictions, one per obstacle, in request order
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/PredictResponse'
        '400':
          $ref: '#/components/responses/Malformed'
        '413':
          $ref: '#/components/responses/TooLarge'
        '415':
          $ref: '#/components/responses/UnsupportedMediaType'
        '422':
          $ref: '#/components/responses/Invalid'
        '429':
          $ref: '#/components/responses/Overloaded'
        '503':
          $ref: '#/components/responses/ShuttingDown'
        '504':
          $ref: '#/components/responses/DeadlineExceeded'
        '500':
          $ref: '#/components/responses/Internal'
        '401':
          $ref: '#/components/responses/Unauthenticated'
  /v1/fleet/plan:
    post:
      operationId: planFleet
      summary: Plan a fleet, deconflicting its UAVs
      description: |
        Plans the UAVs one after another, highest `priority` first (ties in request order),
        each against the shared obstacles and, as obstacles with an intent (`uav:<id>`), the
        final paths of the UAVs planned before it: a polygon whose inscribed circle is that
        UAV's safety distance plus both footprints. One `infeasible` UAV does not fail the
        others (the later ones avoid its escape, or its global path without one). The
        answer has every UAV's plan and the closest approach while both fly of every pair
        that comes within 100 m of its separation.
        Every UAV is planned with the same seed: the same request gives the same answer,
        and a UAV that meets no other gets the path it would get alone. The request's one
        deadline covers the whole fleet.
      requestBody:
        required: true
        content:
          application/json:
            schema:
              $ref: '#/components/schemas/FleetPlanRequest'
      responses:
        '200':
          description: Every UAV's plan and the pairwise separations
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/FleetPlanResponse'
        '400':
          $ref: '#/components/responses/Malformed'
        '413':
          $ref: '#/components/responses/TooLarge'
        '415':
          $ref: '#/components/responses/UnsupportedMediaType'
        '422':
          $ref: '#/components/responses/Invalid'
        '429':
          $ref: '#/components/responses/Overloaded'
        '503':
          $ref: '#/components/responses/ShuttingDown'
        '504':
          $ref: '#/components/responses/DeadlineExceeded'
        '500':
          $ref: '#/components/responses/Internal'
        '401':
          $ref: '#/components/responses/Unauthenticated'
  /v1/geo/plan:
    post:
      operationId: planGeo
      summary: Plan in WGS84 degrees and RFC 3339 times
      description: |
        The same plan as `/v1/plan`, for a problem given in latitude and longitude. veer
        projects it once into an azimuthal-equidistant frame on WGS84 about `origin`
        (default: the first waypoint), plans with the same core, and answers the path in
        degrees with the unchanged local answer as `local`. Send the answered `origin` back
        to keep the frame between calls. A position more than 100 km from the origin is a
        422 naming the field; past 50 km the answer carries a warning.

        Times: `epoch` (RFC 3339) is t = 0; a fix gives `time` (RFC 3339) or `t` (seconds
        after the epoch). Without `epoch`, the latest fix's `time` is t = 0 (and said so
        in `warnings`). Every answered point has `t`, and `time` when the epoch is known.
      parameters:
        - name: format
          in: query
          required: false
          description: >-
            Answer with just one document: `qgc_plan` (the replanned `.plan`, as
            application/json), `geojson` (application/geo+json) or `f3548_volumes` (the
            path's F3548 volumes, a JSON array of `Volume4D`)
          schema:
            type: string
            enum: [qgc_plan, geojson, f3548_volumes]
      requestBody:
        required: true
        content:
          application/json:
            schema:
              $ref: '#/components/schemas/GeoPlanRequest'
      responses:
        '200':
          description: >-
            The plan (also when infeasible); with `format`, just that document
          content:
            application/json:
              schema:
                oneOf:
                  - $ref: '#/components/schemas/GeoPlanResponse'
                  - $ref: '#/components/schemas/QgcPlan'
                  - type: array
                    items:
                      $ref: '#/components/schemas/Volume4D'
            application/geo+json:
              schema:
                $ref: '#/components/schemas/GeoJsonAnswer'
        '409':
          description: >-
            A document was asked for with `format`, but the answer is infeasible: there is no
            path to write (`detail` gives the reason)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '400':
          $ref: '#/components/responses/Malformed'
        '413':
          $ref: '#/components/responses/TooLarge'
        '415':
          $ref: '#/components/responses/UnsupportedMediaType'
        '422':
          $ref: '#/components/responses/Invalid'
        '429':
          $ref: '#/components/responses/Overloaded'
        '503':
          $ref: '#/components/responses/ShuttingDown'
        '504':
          $ref: '#/components/responses/DeadlineExceeded'
        '500':
          $ref: '#/components/responses/Internal'
        '401':
          $ref: '#/components/responses/Unauthenticated'
  /v1/geo/predict:
    post:
      operationId: predictGeo
      summary: Predict obstacle motion in WGS84 degrees
      description: |
        The same prediction as `/v1/predict` for tracks in latitude and longitude; the
        predicted positions come back in degrees, the unchanged local answer as `local`.
        The frame's origin defaults to the first obstacle's latest fix.
      requestBody:
        required: true
        content:
          application/json:
            schema:
              $ref: '#/components/schemas/GeoPredictRequest'
      responses:
        '200':
          description: Predictions, one per obstacle, in request order
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/GeoPredictResponse'
        '400':
          $ref: '#/components/responses/Malformed'
        '413':
          $ref: '#/components/responses/TooLarge'
        '415':
          $ref: '#/components/responses/UnsupportedMediaType'
        '422':
          $ref: '#/components/responses/Invalid'
        '429':
          $ref: '#/components/responses/Overloaded'
        '503':
          $ref: '#/components/responses/ShuttingDown'
        '504':
          $ref: '#/components/responses/DeadlineExceeded'
        '500':
          $ref: '#/components/responses/Internal'
        '401':
          $ref: '#/components/responses/Unauthenticated'
  /v1/geo/fleet/plan:
    post:
      operationId: planGeoFleet
      summary: Plan a fleet in WGS84 degrees, deconflicting its UAVs
      description: |
        `/v1/fleet/plan` for UAVs given as geographic requests: each UAV carries its own
        part of a `/v1/geo/plan` request (path or `.plan`, UAV with its altitude, previous
        plan, outputs), the fleet the shared part (obstacles, GeoJSON, wind, tracking,
        planner). One frame for all, about `origin` (default: the first UAV's first
        waypoint), and one epoch. Each UAV sees the shared obstacles through its own
        altitude band, as `/v1/geo/plan` does. Two UAVs whose altitude bands are further
        apart than their vertical safety distances together are not planned against each
        other; their separation says why (`clear_by_altitude`). A bad field is named by its
        place in the fleet (`uavs[1].global_path[0].latitude_deg`, `obstacles[2].track`).
      requestBody:
        required: true
        content:
          application/json:
            schema:
              $ref: '#/components/schemas/GeoFleetPlanRequest'
      responses:
        '200':
          description: Every UAV's geographic plan and the pairwise separations
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/GeoFleetPlanResponse'
        '400':
          $ref: '#/components/responses/Malformed'
        '413':
          $ref: '#/components/responses/TooLarge'
        '415':
          $ref: '#/components/responses/UnsupportedMediaType'
        '422':
          $ref: '#/components/responses/Invalid'
        '429':
          $ref: '#/components/responses/Overloaded'
        '503':
          $ref: '#/components/responses/ShuttingDown'
        '504':
          $ref: '#/components/responses/DeadlineExceeded'
        '500':
          $ref: '#/components/responses/Internal'
        '401':
          $ref: '#/components/responses/Unauthenticated'
  /healthz:
    get:
      operationId: healthz
      summary: Liveness
      responses:
        '200':
          description: The process is up
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Health'
        '401':
          $ref: '#/components/responses/Unauthenticated'
  /readyz:
    get:
      operationId: readyz
      summary: Readiness
      description: 200 while taking work; 503 once shutdown has begun (draining).
      responses:
        '200':
          description: Ready
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Health'
        '503':
          description: Draining before shutdown
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Health'
        '401':
          $ref: '#/components/responses/Unauthenticated'
  /metrics:
    get:
      operationId: metrics
      summary: Prometheus metrics (OpenMetrics text format)
      responses:
        '200':
          description: Metrics
          content:
            application/openmetrics-text:
              schema:
                type: string
        '401':
          $ref: '#/components/responses/Unauthenticated'
  /openapi.yaml:
    get:
      operationId: openapi
      summary: This document
      responses:
        '200':
          description: The OpenAPI document
          content:
            application/yaml:
              schema:
                type: object
                required: [openapi, info, paths]
        '401':
          $ref: '#/components/responses/Unauthenticated'
components:
  securitySchemes:
    bearer:
      type: http
      scheme: bearer
      description: One of the server's API tokens
    apiKey:
      type: apiKey
      in: header
      name: x-api-key
      description: The same tokens, for clients that cannot set Authorization
  responses:
    Unauthenticated:
      description: Access control is on and the request carries no valid token
      headers:
        WWW-Authenticate:
          schema:
            type: string
      content:
        application/problem+json:
          schema:
            $ref: '#/components/schemas/Problem'
    Malformed:
      description: The body is not well-formed JSON
      content:
        application/problem+json:
          schema:
            $ref: '#/components/schemas/Problem'
    TooLarge:
      description: The body is larger than the configured limit
      content:
        application/problem+json:
          schema:
            $ref: '#/components/schemas/Problem'
    UnsupportedMediaType:
      description: The body is not application/json
      content:
        application/problem+json:
          schema:
            $ref: '#/components/schemas/Problem'
    Invalid:
      description: Well-formed but invalid; `errors` names every offending field
      content:
        application/problem+json:
          schema:
            $ref: '#/components/schemas/Problem'
    Overloaded:
      description: Every planner worker is busy and the queue is full; retry later
      headers:
        Retry-After:
          schema:
            type: integer
      content:
        application/problem+json:
          schema:
            $ref: '#/components/schemas/Problem'
    ShuttingDown:
      description: The service is draining before shutdown; retry on another replica
      headers:
        Retry-After:
          schema:
            type: integer
      content:
        application/problem+json:
          schema:
            $ref: '#/components/schemas/Problem'
    DeadlineExceeded:
      description: The request's deadline passed before planning finished
      content:
        application/problem+json:
          schema:
            $ref: '#/components/schemas/Problem'
    Internal:
      description: A bug in veer (never caused by the request's content)
      content:
        application/problem+json:
          schema:
            $ref: '#/components/schemas/Problem'
  schemas:
    Problem:
      type: object
      description: RFC 9457 problem details
      additionalProperties: false
      required: [type, title, status, detail, errors]
      properties:
        type:
          type: string
          format: uri
        title:
          type: string
        status:
          type: integer
          minimum: 400
          maximum: 599
        detail:
          type: string
        errors:
          type: array
          items:
            $ref: '#/components/schemas/FieldError'
    FieldError:
      type: object
      additionalProperties: false
      required: [field, message]
      properties:
        field:
          type: string
          description: Path of the offending field, e.g. `obstacles[2].polygon`
        message:
          type: string
    Health:
      type: object
      additionalProperties: false
      required: [status]
      properties:
        status:
          type: string
          enum: [ok, ready, draining]
    Coordinate:
      type: number
      minimum: -10000000
      maximum: 10000000
    Point:
      type: object
      description: A point in the local frame, metres
      additionalProperties: false
      required: [x, y]
      properties:
        x:
          $ref: '#/components/schemas/Coordinate'
        y:
          $ref: '#/components/schemas/Coordinate'
    Observation:
      type: object
      description: One observation of an obstacle's reference point
      additionalProperties: false
      required: [t, x, y]
      properties:
        t:
          type: number
          minimum: -1000000000
          maximum: 1000000000
        x:
          $ref: '#/components/schemas/Coordinate'
        y:
          $ref: '#/components/schemas/Coordinate'
        sigma:
          type: number
          exclusiveMinimum: 0
          maximum: 10000
          description: >-
            The sensor's 1-σ position error of this fix, metres per axis. Overrides
            tracking.measurement_noise for this fix. Below 1e-4 m it is taken as 1e-4 m,
            with a warning.
        velocity:
          $ref: '#/components/schemas/Velocity'
    Velocity:
      type: object
      description: >-
        The velocity the source reported with the fix, as ADS-B does. The filters update
        with it, and the acceleration a straight track cannot rule out is measured by it
      additionalProperties: false
      required: [x, y, sigma]
      properties:
        x:
          type: number
          minimum: -10000
          maximum: 10000
          description: East, m/s
        y:
          type: number
          minimum: -10000
          maximum: 10000
          description: North, m/s
        sigma:
          type: number
          exclusiveMinimum: 0
          maximum: 10000
          description: 1-σ of its error, m/s per axis (below 1e-4 taken as 1e-4)
    Motion:
      type: string
      enum: [auto, static, linear, maneuvering]
    Obstacle:
      type: object
      additionalProperties: false
      required: [polygon]
      properties:
        id:
          type: string
          description: Caller's id (default `obstacle-<index>`)
        polygon:
          type: array
          description: >
            A simple polygon, at least 3 vertices; world coordinates when `track` and
            `intent` are absent or empty, otherwise relative to the reference point
          minItems: 3
          items:
            $ref: '#/components/schemas/Point'
        track:
          type: array
          description: Observation history, times strictly increasing
          items:
            $ref: '#/components/schemas/Observation'
        motion:
          $ref: '#/components/schemas/Motion'
        intent:
          type: array
          description: >
            The timed path the obstacle declared (a fleet member's plan, an operational
            intent): at least 2 points, times strictly increasing. Predicted along it,
            held at its first point before and at its last after; with a `track`, the
            track checks it and wins (with a warning) when they disagree. Leave `motion` out
          items:
            $ref: '#/components/schemas/IntentPoint'
        intent_sigma_m:
          type: number
          minimum: 0
          maximum: 10000
          description: With `intent`, its 1-σ position accuracy, metres (default 0)
        intent_sigma_growth_m_s:
          type: number
          minimum: 0
          maximum: 1000
          description: >-
            With `intent`, how fast that σ grows after the intent's first point, m/s
            (default 0)
        time_window:
          $ref: '#/components/schemas/TimeWindow'
        clearance_m:
          type: number
          minimum: 0
          maximum: 10000
          description: >-
            More clearance than the UAV's safety distance this static polygon needs, metres
            (default 0; not with `track`, `intent` or `motion`)
    TimeWindow:
      type: object
      additionalProperties: false
      required: [start, end]
      description: >-
        When a static polygon exists (DESIGN §3.10): from `start` to `end`, seconds, both
        within ±1e9 and `end` not before `start`. Not with `track`, `intent` or `motion`.
      properties:
        start:
          type: number
          minimum: -1000000000
          maximum: 1000000000
        end:
          type: number
          minimum: -1000000000
          maximum: 1000000000
    IntentPoint:
      type: object
      additionalProperties: false
      required: [x, y, t]
      properties:
        x:
          $ref: '#/components/schemas/Coordinate'
        y:
          $ref: '#/components/schemas/Coordinate'
        t:
          type: number
          minimum: -1000000000
          maximum: 1000000000
          description: Time, seconds
        sigma_m:
          type: number
          minimum: 0
          maximum: 10000
          description: >-
            1-σ of the position here, metres, interpolated in time between points: a
            prediction that carries its own uncertainty. On every point or on none, and then
            without `intent_sigma_m` and `intent_sigma_growth_m_s` (422 otherwise)
    Uav:
      type: object
      additionalProperties: false
      required: [speed, safety_distance]
      properties:
        speed:
          type: number
          minimum: 0.01
          maximum: 10000
          description: Airspeed, m/s. The global path flown at it must take at most 1e9 s (with `start_time`), since every time of the answer follows from it
        safety_distance:
          type: number
          minimum: 0
          maximum: 1000000
          description: Required clearance, metres
        start_time:
          type: number
          minimum: -1000000000
          maximum: 1000000000
          description: Time at `global_path[0]` (default 0)
        max_turn_deg:
          type: number
          minimum: 1
          maximum: 180
          description: Heading change per waypoint allowed without penalty (default 120)
        min_waypoint_spacing_m:
          type: number
          minimum: 0
          maximum: 1000
          description: Closest two consecutive waypoints of a replanned answer may be, metres (default 1, 0 for no bound); closer ones are merged where every margin still holds, and a warning names any pair that could not be
    Tracking:
      type: object
      additionalProperties: false
      properties:
        process_noise:
          type: number
          minimum: 0
          maximum: 1000000
          description: >-
            q, the process noise density, for both models. Absent: the calibrated defaults
            (constant velocity 1e-3 m²/s³; CTRA scaled to the maneuver the track shows).
        measurement_noise:
          type: number
          exclusiveMinimum: 0
          maximum: 1000000
          description: >-
            r, the position variance (m²) of every fix without its own sigma. Absent: estimated
            from each track's residuals (3 m for tracks of fewer than 4 fixes, with a warning).
            Residuals far above it replace it with the estimate, with a warning. Below 1e-8 m²
            it is taken as 1e-8 m², with a warning.
        initial_velocity_variance:
          type: number
          exclusiveMinimum: 0
          maximum: 1000000
          description: Accepted and ignored, with a warning; velocity starts from the first two fixes
        confidence:
          type: number
          minimum: 0
          maximum: 10
          description: k, the number of σ added to the safety margin (default 2; a client that flies one plan to its end without asking again should send 2.5)
    Planner:
      type: object
      additionalProperties: false
      properties:
        preset:
          type: string
          enum: [default, paper]
        seed:
          type: integer
          minimum: 0
          maximum: 18446744073709551615
        population:
          type: integer
          minimum: 2
        generations:
          type: integer
          minimum: 1
        crossover_rate:
          type: number
          minimum: 0
          maximum: 1
        mutation_rate:
          type: number
          minimum: 0
          maximum: 1
        sa_iterations:
          type: integer
          minimum: 0
        sa_temperature:
          type: number
          exclusiveMinimum: 0
          maximum: 1000000000
        waypoints:
          type: integer
          minimum: 1
        encoding:
          type: string
          enum: [binary, real]
        stall_generations:
          type: integer
          minimum: 0
          description: Generations without a 0.01 % gain before stopping; 0 never stops early
        time_budget_ms:
          type: integer
          minimum: 1
          description: Wall-clock budget for the whole plan (default 10000)
        on_deadline:
          type: string
          enum: [fail, best_effort]
          description: >
            What to answer when the request's deadline comes first: `fail` (504, the
            default) or `best_effort` (stop searching early, answer the best safe path)
        switch_margin:
          type: number
          minimum: 0
          maximum: 1
          description: >-
            With `previous_plan`: how much faster (a fraction of flight time) a new path
            must be to replace the previous one (default 0.1)
        commit_horizon_s:
          type: number
          minimum: 0
          maximum: 60
          description: >-
            With `previous_plan`: seconds ahead of the vehicle within which the previous
            path is kept as it is while it stays safe (default 1); 0 lets every answer
            move the next waypoint
        hard_horizon_s:
          type: number
          minimum: 0
          maximum: 3600
          description: >-
            Seconds from the start during which the margin safety distance + k·σ is kept
            (default 3: a 1 s replan period and about 2 s to turn away; 3600 keeps it over
            the whole horizon, for a caller that flies the plan to its end); beyond it, the safety distance from the
            predicted polygon and the risk budget `max_risk`, the risk judged with the
            prediction's error at the hard horizon (the vehicle asks again before then)
        max_risk:
          type: number
          minimum: 1.0e-9
          maximum: 1
          description: >-
            The total collision risk (expected entries within the safety distance under
            veer's prediction) allowed beyond the hard horizon (default 0.001)
        hold_after_arrival_s:
          type: number
          minimum: 0
          maximum: 3600
          description: >-
            Seconds the vehicle is taken to wait at the path's end after arriving, judged
            like any stretch of the path (default 10)
    PlanRequest:
      type: object
      additionalProperties: false
      required: [global_path, uav]
      properties:
        global_path:
          type: array
          description: >-
            Waypoints the UAV flies through in order; a detour stays between two of them
            and only leaves one out (with a warning) when no safe detour visits it
          minItems: 2
          items:
            $ref: '#/components/schemas/Point'
        obstacles:
          type: array
          description: Obstacles to avoid (default none)
          items:
            $ref: '#/components/schemas/Obstacle'
        wind:
          $ref: '#/components/schemas/Point'
        uav:
          $ref: '#/components/schemas/Uav'
        tracking:
          $ref: '#/components/schemas/Tracking'
        planner:
          $ref: '#/components/schemas/Planner'
        previous_plan:
          $ref: '#/components/schemas/PreviousPlan'
    FleetUav:
      type: object
      additionalProperties: false
      required: [id, global_path, uav]
      properties:
        id:
          type: string
          minLength: 1
          maxLength: 120
          description: Unique in the fleet; the UAV is `uav:<id>` among the later ones' obstacles
        global_path:
          type: array
          minItems: 2
          items:
            $ref: '#/components/schemas/Point'
        uav:
          $ref: '#/components/schemas/Uav'
        priority:
          type: integer
          format: int64
          description: Higher plans first (default 0; ties in request order)
        footprint_radius_m:
          type: number
          minimum: 0
          maximum: 1000
          description: The radius of its body, metres (default 0), added to each separation it needs
        previous_plan:
          $ref: '#/components/schemas/PreviousPlan'
        max_delay_s:
          type: number
          minimum: 0
          maximum: 3600
          description: When no detour keeps its separation, how much later than `uav.start_time` it may leave, seconds (default none; not with `previous_plan`). The answer's `delay_s` says what it was given
        min_speed:
          type: number
          minimum: 0.01
          description: When no detour keeps its separation, the slowest it may fly, m/s, at most `uav.speed` (default none). The answer's `speed` says what it was given
    FleetPlanRequest:
      type: object
      additionalProperties: false
      required: [uavs]
      properties:
        uavs:
          type: array
          minItems: 1
          description: The UAVs (at most `--max-fleet`, default 500)
          items:
            $ref: '#/components/schemas/FleetUav'
        obstacles:
          type: array
          description: Obstacles every UAV avoids
          items:
            $ref: '#/components/schemas/Obstacle'
        wind:
          $ref: '#/components/schemas/Point'
        tracking:
          $ref: '#/components/schemas/Tracking'
        planner:
          $ref: '#/components/schemas/Planner'
    FleetUavResult:
      type: object
      additionalProperties: false
      required: [id, order, plan]
      properties:
        id:
          type: string
        order:
          type: integer
          minimum: 0
          description: Its place in the planning order, 0 first
        plan:
          $ref: '#/components/schemas/PlanResponse'
        delay_s:
          type: number
          description: The later departure it was given, seconds (only when `max_delay_s` was used); its path starts that much after `uav.start_time`
        speed:
          type: number
          description: The lower speed it was given, m/s (only when `min_speed` was used)
    Separation:
      type: object
      additionalProperties: false
      required: [a, b, min_distance_m, t, required_m]
      properties:
        a:
          type: string
        b:
          type: string
        min_distance_m:
          type: [number, 'null']
          description: >-
            Their smallest distance while both fly (from the later start to the earlier
            arrival), metres; null when their flights do not overlap
        t:
          type: [number, 'null']
          description: When, seconds
        required_m:
          type: number
          description: The sum of their safety distances and footprints, metres
        clear_by_altitude:
          type: string
          description: >-
            Geographic fleets: why the pair cannot meet whatever their paths (their altitude
            bands are further apart than their vertical safety distances together); such a
            pair is not planned against each other
    FleetPlanResponse:
      type: object
      additionalProperties: false
      required: [uavs, separations, deconflicted, seed, elapsed_ms]
      properties:
        uavs:
          type: array
          description: One per UAV, in request order
          items:
            $ref: '#/components/schemas/FleetUavResult'
        separations:
          type: array
          description: Every pair whose paths come within 100 m of its separation while both fly (the others are farther apart), the least spare separation first
          items:
            $ref: '#/components/schemas/Separation'
        deconflicted:
          type: boolean
          description: Every pair keeps its required separation and no UAV is infeasible
        seed:
          type: integer
          format: uint64
        elapsed_ms:
          type: number
    PreviousPlan:
      type: object
      description: >-
        The path the vehicle is flying now, as veer answered it (send the last answer's
        `path` back, with `global_path` still the mission from where the vehicle is). It is
        kept, from the vehicle's position on, unless a new path is faster by more than
        `planner.switch_margin`, it no longer keeps the margins, or it no longer visits the
        mission's waypoints and ends where the mission does; `continuity` says which.
      additionalProperties: false
      required: [path]
      properties:
        path:
          type: array
          minItems: 2
          items:
            $ref: '#/components/schemas/PathPoint'
    PathPoint:
      type: object
      additionalProperties: false
      required: [x, y, t, source]
      properties:
        x:
          type: number
        y:
          type: number
        t:
          type: number
          description: Arrival time
        source:
          type: string
          enum: [global, local]
    PredictedPoint:
      type: object
      additionalProperties: false
      required: [t, x, y, sigma, rotation, rotation_sigma]
      properties:
        t:
          type: number
        x:
          type: number
        y:
          type: number
        sigma:
          type: number
          minimum: 0
          description: √(largest eigenvalue of the position covariance)
        rotation:
          type: number
          description: >-
            Predicted heading change since the last fix, radians counter-clockwise; the polygon
            turns by it about the reference point (maneuvering model with a significant turn
            rate; else 0)
        rotation_sigma:
          type: number
          minimum: 0
          description: 1-σ of that heading change, radians
    MeasurementNoise:
      type: object
      additionalProperties: false
      required: [sigma, source]
      properties:
        sigma:
          type: number
          minimum: 0
          description: 1-σ per axis, metres (root of the mean variance over the track)
        source:
          type: string
          enum: [given, per_observation, estimated, default]
        dof:
          type: integer
          minimum: 0
          description: Degrees of freedom of an estimate
    MotionClass:
      type: string
      enum: [static, linear, maneuvering, intent]
    ObstacleResult:
      type: object
      additionalProperties: false
      required: [id, motion, reason, threat, min_clearance_global, min_clearance, predicted]
      properties:
        id:
          type: string
        motion:
          $ref: '#/components/schemas/MotionClass'
        reason:
          type: string
        measurement_noise:
          $ref: '#/components/schemas/MeasurementNoise'
        threat:
          type: boolean
        min_clearance_global:
          type: [number, 'null']
          description: Smallest distance from the global path (negative = penetration depth)
        min_clearance:
          type: [number, 'null']
          description: Smallest distance from the returned path
        predicted:
          type: array
          items:
            $ref: '#/components/schemas/PredictedPoint'
        risk:
          type: number
          minimum: 0
          description: >-
            The collision risk the returned path runs against it: the expected number of
            times it comes within the safety distance of the polygon under veer's Gaussian
            prediction, the hold at the end included (absent when infeasible)
        risk_peak_t:
          type: number
          description: When the largest part of that risk is run, seconds (absent when it is 0)
    Safety:
      type: object
      description: What the answer promises, the rule it was planned by and the risk its path runs
      additionalProperties: false
      required: [safety_distance_m, confidence, hard_horizon_s, prediction_horizon_s, max_risk,
                 hold_after_arrival_s, risk, risk_beyond_hard_horizon, risk_flown_blind]
      properties:
        safety_distance_m:
          type: number
          description: Kept from every obstacle throughout, metres
        confidence:
          type: number
          description: k of the margin safety distance + k·σ kept within the hard horizon
        hard_horizon_s:
          type: [number, 'null']
          description: >-
            How long after the start that margin was kept, seconds: `planner.hard_horizon_s`,
            at most the prediction horizon (null when the request could not be timed)
        prediction_horizon_s:
          type: [number, 'null']
          description: How far ahead predictions were trusted, seconds after the start
        max_risk:
          type: number
          description: The largest risk allowed beyond the hard horizon
        hold_after_arrival_s:
          type: number
          description: How long the vehicle is taken to wait at the path's end, seconds
        risk:
          type: [number, 'null']
          minimum: 0
          description: >-
            The path's total collision risk from the start, the hold included (null when
            infeasible): a bound on the chance of coming within the safety distance of any
            obstacle under veer's prediction
        risk_beyond_hard_horizon:
          type: [number, 'null']
          minimum: 0
          description: The part of it the budget counts, moving obstacles beyond the hard horizon
        risk_flown_blind:
          type: [number, 'null']
          minimum: 0
          description: >-
            The path's total risk if it were flown to its end without asking again, the
            error growing to the horizon (`risk` itself under one tier; null when
            infeasible). Two tiers judge the far error as it will be when the vehicle asks
            again, so their `risk` is not a blind flight's
    ConvergencePoint:
      type: object
      additionalProperties: false
      required: [generation, best, mean]
      properties:
        generation:
          type: integer
          minimum: 0
        best:
          type: number
        mean:
          type: number
    Window:
      type: object
      additionalProperties: false
      required: [obstacle_ids, entry, exit, initial_detour, generations, converged_at,
                 stop_reason, evaluations, convergence]
      properties:
        obstacle_ids:
          type: array
          items:
            type: string
        entry:
          $ref: '#/components/schemas/PathPointXY'
        exit:
          $ref: '#/components/schemas/PathPointXY'
        initial_detour:
          type: array
          items:
            $ref: '#/components/schemas/PathPointXY'
        generations:
          type: integer
          minimum: 0
        converged_at:
          type: integer
          minimum: 0
        stop_reason:
          type: string
          enum: [generations, stall, time_budget, deadline]
        evaluations:
          type: integer
          minimum: 0
        convergence:
          type: array
          items:
            $ref: '#/components/schemas/ConvergencePoint'
    PathPointXY:
      type: object
      description: A point of an answer (not bounded like request coordinates)
      additionalProperties: false
      required: [x, y]
      properties:
        x:
          type: number
        y:
          type: number
    PlanResponse:
      type: object
      additionalProperties: false
      required: [status, path, obstacles, windows, length, global_length, flight_time,
                 min_clearance, seed, elapsed_ms, reason, conflicting_obstacles, warnings,
                 safety]
      properties:
        status:
          type: string
          enum: [clear, replanned, infeasible]
        path:
          type: array
          description: The path to fly (empty when infeasible)
          items:
            $ref: '#/components/schemas/PathPoint'
        obstacles:
          type: array
          items:
            $ref: '#/components/schemas/ObstacleResult'
        windows:
          type: array
          items:
            $ref: '#/components/schemas/Window'
        length:
          type: number
          minimum: 0
        global_length:
          type: number
          minimum: 0
        flight_time:
          type: number
        min_clearance:
          type: [number, 'null']
        seed:
          type: integer
          minimum: 0
          description: The seed used (drawn at random when the request gave none)
        elapsed_ms:
          type: number
          minimum: 0
        reason:
          type: [string, 'null']
          description: Why the plan is infeasible
        conflicting_obstacles:
          type: array
          items:
            type: string
        warnings:
          type: array
          description: >-
            Numerical trouble that was worked around, and every global waypoint the path
            had to leave out ("waypoint (x, y) skipped: no safe detour visits it"); otherwise
            a replanned path visits every global waypoint
          items:
            type: string
        escape:
          $ref: '#/components/schemas/Escape'
        continuity:
          $ref: '#/components/schemas/Continuity'
        safety:
          $ref: '#/components/schemas/Safety'
    Continuity:
      type: object
      description: With `previous_plan`, whether the answer keeps it
      additionalProperties: false
      required: [kind, cause, reason]
      properties:
        kind:
          type: string
          enum: [kept, switched, new]
          description: >-
            `kept`: the answer is the previous path from where the vehicle is; `switched`:
            replaced (unsafe, or beaten by the switch margin); `new`: it could not be compared
        cause:
          type: string
          enum: [still_safe, nothing_better, faster, refined, unsafe, unflyable, not_comparable]
          description: >-
            Why, as a class: kept because `still_safe` (no new path beats it by the switch
            margin) or `nothing_better` (the new search found no safe path); switched because
            a new path is `faster` by more than the margin, or `refined` (it passes every
            obstacle on the same side as the previous one and is faster by more than
            0.5 %), the previous one is `unsafe`
            under the new prediction or `unflyable` in this wind; new because it is
            `not_comparable` (not a path for this mission from here)
        reason:
          type: string
    Escape:
      type: object
      description: >-
        When infeasible: the best move there is, NOT a safe path. Of the short paths the UAV
        can fly from its start (straight on, or two legs), the one that runs the least risk
        near-term first (the chance of being within the safety distance of an obstacle,
        integrated over the next two horizons with a weight halving every `horizon_s` / 2
        seconds), the nearest to the mission among equals. Fly it rather than a path veer
        found unsafe, and ask again.
      additionalProperties: false
      required: [path, horizon_s, shortfall_m, risk]
      properties:
        path:
          type: array
          items:
            $ref: '#/components/schemas/PathPoint'
        horizon_s:
          type: number
          description: How far ahead it was judged, seconds
        shortfall_m:
          type: number
          description: >-
            Its worst shortfall of clearance below the required margin, metres (0: it keeps
            every margin over the horizon, but no safe path was found on from there)
        min_clearance_m:
          type: number
          description: Its smallest distance to any obstacle, metres (negative inside one)
        risk:
          type: number
          minimum: 0
          description: >-
            The collision risk it runs over `horizon_s`: the chance of being within the
            safety distance now plus the expected entries while it flies, under veer's
            prediction
    PredictRequest:
      type: object
      additionalProperties: false
      required: [obstacles, times]
      properties:
        obstacles:
          type: array
          items:
            $ref: '#/components/schemas/Obstacle'
        tracking:
          $ref: '#/components/schemas/Tracking'
        times:
          type: array
          description: Times to predict at, seconds
          items:
            type: number
            minimum: -1000000000
            maximum: 1000000000
    Estimate:
      type: object
      additionalProperties: false
      required: [t, labels, state, covariance]
      properties:
        t:
          type: [number, 'null']
          description: Time of the estimate (null for an obstacle without a track)
        labels:
          description: >-
            Names of the state components: [x, y] static; [x, y, vx, vy] linear;
            [x, y, heading, speed, turn_rate, acceleration] maneuvering, when the turn-rate
            model is the likelier of the two the prediction mixes; [x, y, vx, vy, ax, ay]
            maneuvering, when the constant-acceleration model is
          type: array
          items:
            type: string
        state:
          type: array
          items:
            type: number
        covariance:
          type: array
          description: Row-major rows
          items:
            type: array
            items:
              type: number
    ObstaclePrediction:
      type: object
      additionalProperties: false
      required: [id, motion, reason, estimate, predicted]
      properties:
        id:
          type: string
        motion:
          $ref: '#/components/schemas/MotionClass'
        reason:
          type: string
        measurement_noise:
          $ref: '#/components/schemas/MeasurementNoise'
        estimate:
          $ref: '#/components/schemas/Estimate'
        predicted:
          type: array
          items:
            $ref: '#/components/schemas/PredictedPoint'
    PredictResponse:
      type: object
      additionalProperties: false
      required: [obstacles, warnings]
      properties:
        obstacles:
          type: array
          items:
            $ref: '#/components/schemas/ObstaclePrediction'
        warnings:
          type: array
          items:
            type: string
    Latitude:
      type: number
      minimum: -90
      maximum: 90
      description: Degrees north (WGS84)
    Longitude:
      type: number
      minimum: -180
      maximum: 180
      description: Degrees east (WGS84)
    DateTime:
      type: string
      format: date-time
      description: RFC 3339, with an offset (`Z` or `±hh:mm`)
    GeoPosition:
      type: object
      description: A position in degrees
      additionalProperties: false
      required: [latitude_deg, longitude_deg]
      properties:
        latitude_deg:
          $ref: '#/components/schemas/Latitude'
        longitude_deg:
          $ref: '#/components/schemas/Longitude'
        altitude_m:
          type: number
          description: Altitude, metres (kept; planning is horizontal)
    GeoFix:
      type: object
      description: >-
        One fix of a tracked obstacle; exactly one of `time` and `t`
      additionalProperties: false
      required: [latitude_deg, longitude_deg]
      properties:
        time:
          $ref: '#/components/schemas/DateTime'
        t:
          type: number
          description: Seconds after the epoch
        latitude_deg:
          $ref: '#/components/schemas/Latitude'
        longitude_deg:
          $ref: '#/components/schemas/Longitude'
        accuracy_h_m:
          type: number
          exclusiveMinimum: 0
          description: >-
            Horizontal accuracy, metres: the radius holding the true position with 95 %
            probability (σ per axis = r95 / 2.448)
        nacp:
          type: integer
          minimum: 1
          maximum: 11
          description: >-
            ADS-B Navigation Accuracy Category for Position (instead of accuracy_h_m): its
            EPU bound is taken as the 95 % radius (11: 3 m, 10: 10 m, 9: 30 m, 8: 0.05 NM …)
        accuracy_h:
          type: string
          enum: [HA10NM, HA4NM, HA2NM, HA1NM, HA05NM, HA03NM, HA01NM, HA005NM, HA30m, HA10m,
                 HA3m, HA1m]
          description: >-
            Remote ID (ASTM F3411) horizontal accuracy (instead of accuracy_h_m): its bound is
            taken as the 95 % radius
        altitude_m:
          type: number
          minimum: -100000
          maximum: 100000
          description: Altitude, metres, in the request's one vertical reference
        accuracy_v_m:
          type: number
          minimum: 0
          maximum: 100000
          description: Vertical accuracy, metres (95 % half-width)
        heading_deg:
          type: number
          minimum: 0
          maximum: 360
          description: >-
            Course over ground, degrees clockwise from true north (MAVSDK AdsbVehicle), given
            with horizontal_velocity_m_s. A track of one fix with a velocity is flown on at
            that velocity; a longer track uses its fixes' velocities when their accuracy is
            given (accuracy_velocity_m_s, nacv or accuracy_speed), else its positions only.
        horizontal_velocity_m_s:
          type: number
          minimum: 0
          maximum: 400
          description: Ground speed, m/s, given with heading_deg
        tslc_s:
          type: number
          minimum: 0
          maximum: 3600
          description: >-
            Time since last communication (ADS-B), seconds: the position is this much older
            than the fix's time
        accuracy_velocity_m_s:
          type: number
          exclusiveMinimum: 0
          maximum: 400
          description: >-
            The velocity's accuracy, m/s: the radius holding the true horizontal velocity
            with 95 % probability (σ per axis = r95 / 2.448). Needs heading_deg and
            horizontal_velocity_m_s; at most one of this, nacv and accuracy_speed
        nacv:
          type: integer
          minimum: 1
          maximum: 4
          description: ADS-B NACv (1 10 m/s, 2 3 m/s, 3 1 m/s, 4 0.3 m/s at 95 %), instead of accuracy_velocity_m_s
        accuracy_speed:
          type: string
          enum: [SA10mps, SA3mps, SA1mps, SA03mps]
          description: Remote ID (ASTM F3411) speed accuracy, instead of accuracy_velocity_m_s
    AltitudeBand:
      type: object
      description: An altitude band, metres, in the request's one vertical reference
      additionalProperties: false
      required: [min, max]
      properties:
        min:
          type: number
          minimum: -100000
          maximum: 100000
        max:
          type: number
          minimum: -100000
          maximum: 100000
    Footprint:
      type: object
      description: >-
        The outline around a tracked point: exactly one of a circle radius and a polygon
        (metres east and north of the point)
      additionalProperties: false
      properties:
        radius_m:
          type: number
          exclusiveMinimum: 0
          maximum: 100000
        polygon:
          type: array
          items:
            $ref: '#/components/schemas/Point'
    GeoObstacle:
      type: object
      description: >-
        A static obstacle (`polygon` in degrees, no `track`), a tracked one (`track` with
        `footprint`, or with `polygon` in degrees drawn at the latest fix), or one that
        declared its `intent`
      additionalProperties: false
      properties:
        id:
          type: string
          description: Caller's id (default `obstacle-<index>`)
        polygon:
          type: array
          items:
            $ref: '#/components/schemas/GeoPosition'
        footprint:
          $ref: '#/components/schemas/Footprint'
        track:
          type: array
          description: Fixes, oldest first
          items:
            $ref: '#/components/schemas/GeoFix'
        motion:
          $ref: '#/components/schemas/Motion'
        altitude_m:
          $ref: '#/components/schemas/AltitudeBand'
        intent:
          type: array
          description: >-
            The timed path it declared, at least 2 points, times strictly increasing (an
            RFC 3339 `time` needs the request's `epoch`); with `footprint`, or `polygon` in
            degrees drawn at the latest fix or, without a track, at the intent's first point
          items:
            $ref: '#/components/schemas/GeoIntentPoint'
        intent_sigma_m:
          type: number
          minimum: 0
          maximum: 10000
          description: With `intent`, its 1-σ position accuracy, metres (default 0)
        intent_sigma_growth_m_s:
          type: number
          minimum: 0
          maximum: 1000
          description: With `intent`, how fast that σ grows after its first point, m/s (default 0)
    GeoIntentPoint:
      type: object
      additionalProperties: false
      required: [latitude_deg, longitude_deg]
      properties:
        time:
          $ref: '#/components/schemas/DateTime'
        t:
          type: number
          description: Seconds after the epoch
        latitude_deg:
          $ref: '#/components/schemas/Latitude'
        longitude_deg:
          $ref: '#/components/schemas/Longitude'
        sigma_m:
          type: number
          minimum: 0
          maximum: 10000
          description: 1-σ of the position here, metres, as `IntentPoint.sigma_m`
    GeoUav:
      type: object
      description: >-
        The UAV as in `Uav`, with its altitude. An obstacle whose altitudes (its band, or
        its fixes' altitudes widened by their accuracy and by the fastest climb seen) stay
        clear of the UAV's by `vertical_safety_m` is no threat and is left out of the plan
      additionalProperties: false
      required: [speed, safety_distance]
      properties:
        speed:
          type: number
          minimum: 0.01
          maximum: 10000
          description: Airspeed, m/s, as in `Uav`
        safety_distance:
          type: number
          minimum: 0
          maximum: 1000000
          description: Required horizontal clearance, metres
        start_time:
          type: number
          minimum: -1000000000
          maximum: 1000000000
          description: Seconds after the epoch at global_path[0] (default 0)
        max_turn_deg:
          type: number
          minimum: 1
          maximum: 180
        altitude_m:
          type: number
          minimum: -100000
          maximum: 100000
          description: The UAV's altitude where the waypoints give none
        vertical_safety_m:
          type: number
          minimum: 0
          description: Required vertical clearance, metres (default `safety_distance`)
        min_waypoint_spacing_m:
          type: number
          minimum: 0
          maximum: 1000
          description: Closest two consecutive waypoints of a replanned answer may be, metres (default 1, 0 for no bound); closer ones are merged where every margin still holds, and a warning names any pair that could not be
        lateral_error_m:
          type: number
          exclusiveMinimum: 0
          maximum: 1000
          description: How far it may stray sideways from its path (navigation and flight-technical error), metres (default 10); its `f3548_volumes` are that wide
        vertical_error_m:
          type: number
          minimum: 0
          maximum: 1000
          description: How far it may stray from its altitude, metres (default 10)
        time_error_s:
          type: number
          minimum: 0
          maximum: 3600
          description: How far ahead of or behind its plan's times it may run, seconds (default 5); widens its volumes' times and the intents it keeps clear of
    GeoObstacleResult:
      type: object
      additionalProperties: false
      required: [id, threat, reason]
      properties:
        id:
          type: string
        threat:
          type: boolean
          description: Planned against, or cleared (by altitude, or horizontally)
        reason:
          type: string
        altitude_m:
          $ref: '#/components/schemas/AltitudeBand'
        priority:
          type: integer
          format: int64
          description: An operational intent's priority (its volumes only)
    GeoJsonFeatureCollection:
      type: object
      description: >-
        More static obstacles (RFC 7946; positions are [longitude, latitude]): Polygon and
        MultiPolygon features (holes are not used), and Point features with a `radius_m`
        property. `altitude_min_m` and `altitude_max_m` properties give an altitude band;
        the feature's `id` (or an `id` property) names the obstacle, a MultiPolygon's parts
        `<id>/<n>`.
      required: [type, features]
      properties:
        type:
          type: string
          enum: [FeatureCollection]
        features:
          type: array
          items:
            type: object
            required: [type, geometry]
            properties:
              type:
                type: string
                enum: [Feature]
              geometry:
                type: object
                required: [type, coordinates]
                properties:
                  type:
                    type: string
                    enum: [Polygon, MultiPolygon, Point]
                  coordinates:
                    type: array
              properties:
                type: [object, 'null']
    GeoWind:
      type: object
      description: Wind, by where it blows towards
      additionalProperties: false
      required: [north_m_s, east_m_s]
      properties:
        north_m_s:
          type: number
        east_m_s:
          type: number
    GeoPlanRequest:
      type: object
      description: Exactly one of `global_path` and `qgc_plan` gives the path
      additionalProperties: false
      required: [uav]
      properties:
        origin:
          $ref: '#/components/schemas/GeoPosition'
        epoch:
          $ref: '#/components/schemas/DateTime'
        global_path:
          type: array
          description: Waypoints flown in order, as in `PlanRequest`
          items:
            $ref: '#/components/schemas/GeoPosition'
        qgc_plan:
          type: object
          description: >-
            A QGroundControl `.plan` document: the mission's SimpleItems with a position
            (NAV commands in a global frame) are the path, in order, with their altitudes
            (relative ones above the planned home); the planned home is the default origin;
            geofence exclusion polygons and circles are obstacles, inclusion ones are kept
            by walls outside their edges. A survey or corridor scan (ComplexItem) is flown as
            its own items; complex items without them are refused.
        obstacles:
          type: array
          description: Obstacles to avoid (default none; a `.plan`'s geofence may be all there is)
          items:
            $ref: '#/components/schemas/GeoObstacle'
        obstacles_geojson:
          $ref: '#/components/schemas/GeoJsonFeatureCollection'
        wind:
          $ref: '#/components/schemas/GeoWind'
        uav:
          $ref: '#/components/schemas/GeoUav'
        tracking:
          $ref: '#/components/schemas/Tracking'
        planner:
          $ref: '#/components/schemas/Planner'
        outputs:
          type: array
          description: >-
            Documents to add to the answer: `qgc_plan`, the mission (the request's `.plan`,
            or one made from `global_path`) with the detours spliced in as NAV_WAYPOINT items;
            `geojson`, the answer as a FeatureCollection; `f3548_volumes`, the path as F3548
            `Volume4D`s (needs `epoch` and the UAV's altitude)
          items:
            type: string
            enum: [qgc_plan, geojson, f3548_volumes]
        previous_plan:
          $ref: '#/components/schemas/GeoPreviousPlan'
        operational_intents:
          type: array
          description: >-
            Other operators' ASTM F3548 operational intents (DESIGN §9.7), as the UTM API
            spells them; `reference` may be left out. Each volume is an obstacle there
            only from its `time_start` to its `time_end` (widened by `uav.time_error_s`) and
            between its altitudes (W84 metres, compared with the UAV's as given): Accepted
            and Activated intents fly `volumes`, Nonconforming and Contingent ones
            `off_nominal_volumes`. Intents of a lower `priority` than this flight's are
            reported, not avoided. Needs `epoch`
          items:
            $ref: '#/components/schemas/OperationalIntent'
        priority:
          type: integer
          format: int64
          description: This flight's F3548 priority (default 0)
    GeoFleetUav:
      type: object
      description: One UAV of a geographic fleet, its own part of a `GeoPlanRequest`
      additionalProperties: false
      required: [id, uav]
      properties:
        id:
          type: string
          minLength: 1
          maxLength: 120
          description: Unique in the fleet; the UAV is `uav:<id>` among the later ones' obstacles
        global_path:
          type: array
          description: Its waypoints (or `qgc_plan`)
          items:
            $ref: '#/components/schemas/GeoPosition'
        qgc_plan:
          type: object
          description: Its mission as a QGroundControl `.plan`, as in `GeoPlanRequest`
        uav:
          $ref: '#/components/schemas/GeoUav'
        priority:
          type: integer
          format: int64
          description: Higher plans first (default 0; ties in request order)
        footprint_radius_m:
          type: number
          minimum: 0
          maximum: 1000
          description: The radius of its body, metres (default 0), added to each separation it needs
        previous_plan:
          $ref: '#/components/schemas/GeoPreviousPlan'
        max_delay_s:
          type: number
          minimum: 0
          maximum: 3600
          description: When no detour keeps its separation, how much later than `uav.start_time` it may leave, seconds (default none; not with `previous_plan`). The answer's `delay_s` says what it was given
        min_speed:
          type: number
          minimum: 0.01
          description: When no detour keeps its separation, the slowest it may fly, m/s, at most `uav.speed` (default none). The answer's `speed` says what it was given
        outputs:
          type: array
          description: Documents to add to its answer, as in `GeoPlanRequest`
          items:
            type: string
            enum: [qgc_plan, geojson, f3548_volumes]
    GeoFleetPlanRequest:
      type: object
      additionalProperties: false
      required: [uavs]
      properties:
        origin:
          $ref: '#/components/schemas/GeoPosition'
        epoch:
          $ref: '#/components/schemas/DateTime'
        uavs:
          type: array
          minItems: 1
          description: The UAVs (at most `--max-fleet`, default 500)
          items:
            $ref: '#/components/schemas/GeoFleetUav'
        obstacles:
          type: array
          description: Obstacles every UAV avoids, each cleared by altitude per UAV
          items:
            $ref: '#/components/schemas/GeoObstacle'
        obstacles_geojson:
          $ref: '#/components/schemas/GeoJsonFeatureCollection'
        wind:
          $ref: '#/components/schemas/GeoWind'
        tracking:
          $ref: '#/components/schemas/Tracking'
        planner:
          $ref: '#/components/schemas/Planner'
        operational_intents:
          type: array
          description: >-
            Other operators' F3548 operational intents, as in `GeoPlanRequest`: each UAV
            keeps clear of those of its `priority` and higher
          items:
            $ref: '#/components/schemas/OperationalIntent'
    GeoFleetUavResult:
      type: object
      additionalProperties: false
      required: [id, order, plan]
      properties:
        id:
          type: string
        order:
          type: integer
          minimum: 0
          description: Its place in the planning order, 0 first
        plan:
          $ref: '#/components/schemas/GeoPlanResponse'
        delay_s:
          type: number
          description: The later departure it was given, seconds (only when `max_delay_s` was used); its path starts that much after `uav.start_time`
        speed:
          type: number
          description: The lower speed it was given, m/s (only when `min_speed` was used)
    GeoFleetPlanResponse:
      type: object
      additionalProperties: false
      required: [origin, uavs, separations, deconflicted, seed, elapsed_ms]
      properties:
        origin:
          $ref: '#/components/schemas/GeoPosition'
        epoch:
          $ref: '#/components/schemas/DateTime'
        uavs:
          type: array
          description: One per UAV, in request order
          items:
            $ref: '#/components/schemas/GeoFleetUavResult'
        separations:
          type: array
          description: Every pair whose paths come within 100 m of its separation while both fly, in metres, the least spare separation first
          items:
            $ref: '#/components/schemas/Separation'
        deconflicted:
          type: boolean
          description: >-
            Every pair keeps its required separation or is clear by altitude, and no UAV is
            infeasible
        seed:
          type: integer
          format: uint64
        elapsed_ms:
          type: number
    GeoPreviousPlan:
      type: object
      description: >-
        The path the vehicle is flying now: the last answer's `path` (its `t` is read), with
        `global_path` the mission from where the vehicle is; as `PreviousPlan`
      additionalProperties: false
      required: [path]
      properties:
        path:
          type: array
          minItems: 2
          items:
            $ref: '#/components/schemas/GeoPathPoint'
    GeoPathPoint:
      type: object
      additionalProperties: false
      required: [latitude_deg, longitude_deg, t, source]
      properties:
        latitude_deg:
          type: number
        longitude_deg:
          type: number
        t:
          type: number
          description: Arrival, seconds after the epoch
        time:
          $ref: '#/components/schemas/DateTime'
        source:
          type: string
          enum: [global, local]
    GeoPlanResponse:
      type: object
      additionalProperties: false
      required: [origin, path, obstacles, local, warnings]
      properties:
        origin:
          $ref: '#/components/schemas/GeoPosition'
        epoch:
          $ref: '#/components/schemas/DateTime'
        path:
          type: array
          description: The path to fly in degrees (empty when infeasible)
          items:
            $ref: '#/components/schemas/GeoPathPoint'
        obstacles:
          type: array
          description: Every obstacle, in request order
          items:
            $ref: '#/components/schemas/GeoObstacleResult'
        altitude_m:
          $ref: '#/components/schemas/AltitudeBand'
        local:
          $ref: '#/components/schemas/PlanResponse'
        warnings:
          type: array
          description: What the conversion noticed (the local answer has its own)
          items:
            type: string
        qgc_plan:
          $ref: '#/components/schemas/QgcPlan'
        geojson:
          $ref: '#/components/schemas/GeoJsonAnswer'
        escape:
          type: array
          description: When infeasible, `local.escape` in degrees (not a safe path)
          items:
            $ref: '#/components/schemas/GeoPathPoint'
        f3548_volumes:
          type: array
          description: >-
            When asked for in `outputs` and the answer has a path: the path as F3548
            volumes (DESIGN §9.7), each a stretch buffered by `uav.lateral_error_m` (a
            convex polygon), its times widened by `uav.time_error_s`, between the UAV's
            altitudes widened by `uav.vertical_error_m`; none meets an intent of this
            flight's priority or higher
          items:
            $ref: '#/components/schemas/Volume4D'
    LatLngPoint:
      type: object
      description: F3548 `LatLngPoint`
      additionalProperties: false
      required: [lat, lng]
      properties:
        lat:
          type: number
          format: double
          minimum: -90
          maximum: 90
        lng:
          type: number
          format: double
          minimum: -180
          maximum: 180
    Altitude:
      type: object
      description: F3548 `Altitude`
      additionalProperties: false
      required: [value, reference, units]
      properties:
        value:
          type: number
          format: double
          minimum: -8000
          maximum: 100000
        reference:
          type: string
          enum: [W84]
        units:
          type: string
          enum: [M]
    Radius:
      type: object
      description: F3548 `Radius`
      additionalProperties: false
      required: [value, units]
      properties:
        value:
          type: number
          format: float
          exclusiveMinimum: 0
        units:
          type: string
          enum: [M]
    Time:
      type: object
      description: F3548 `Time`
      additionalProperties: false
      required: [value, format]
      properties:
        value:
          type: string
          format: date-time
          description: RFC 3339; the time zone must be `Z`
        format:
          type: string
          enum: [RFC3339]
    Circle:
      type: object
      description: F3548 `Circle`
      additionalProperties: false
      properties:
        center:
          $ref: '#/components/schemas/LatLngPoint'
        radius:
          $ref: '#/components/schemas/Radius'
    Polygon:
      type: object
      description: >-
        F3548 `Polygon`: edges are the shortest paths between vertices, which may not be
        duplicated (the last is not the first again)
      additionalProperties: false
      required: [vertices]
      properties:
        vertices:
          type: array
          minItems: 3
          items:
            $ref: '#/components/schemas/LatLngPoint'
    Volume3D:
      type: object
      description: F3548 `Volume3D`; exactly one outline
      additionalProperties: false
      properties:
        outline_circle:
          $ref: '#/components/schemas/Circle'
        outline_polygon:
          $ref: '#/components/schemas/Polygon'
        altitude_lower:
          $ref: '#/components/schemas/Altitude'
        altitude_upper:
          $ref: '#/components/schemas/Altitude'
    Volume4D:
      type: object
      description: F3548 `Volume4D`
      additionalProperties: false
      required: [volume]
      properties:
        volume:
          $ref: '#/components/schemas/Volume3D'
        time_start:
          $ref: '#/components/schemas/Time'
        time_end:
          $ref: '#/components/schemas/Time'
    OperationalIntentReference:
      type: object
      description: >-
        F3548 `OperationalIntentReference`. The API also requires `manager`,
        `uss_availability`, `version`, `time_start`, `time_end`, `uss_base_url` and
        `subscription_id`; veer plans with `id` (1 to 100 bytes) and `state` and checks the
        others it is given
      additionalProperties: false
      required: [id, state]
      properties:
        id:
          type: string
          minLength: 1
          maxLength: 100
        manager:
          type: string
        uss_availability:
          type: string
          enum: [Unknown, Normal, Down]
        version:
          type: integer
          format: int32
        state:
          type: string
          enum: [Accepted, Activated, Nonconforming, Contingent]
        ovn:
          type: string
          minLength: 16
          maxLength: 128
        time_start:
          $ref: '#/components/schemas/Time'
        time_end:
          $ref: '#/components/schemas/Time'
        uss_base_url:
          type: string
        subscription_id:
          type: string
    OperationalIntentDetails:
      type: object
      description: F3548 `OperationalIntentDetails`
      additionalProperties: false
      properties:
        volumes:
          type: array
          default: []
          items:
            $ref: '#/components/schemas/Volume4D'
        off_nominal_volumes:
          type: array
          default: []
          items:
            $ref: '#/components/schemas/Volume4D'
        priority:
          type: integer
          default: 0
    OperationalIntent:
      type: object
      description: >-
        F3548 `OperationalIntent`. veer also takes one without `reference` (its `volumes`
        are flown, its id is `intent-<index>`)
      required: [details]
      additionalProperties: false
      properties:
        reference:
          $ref: '#/components/schemas/OperationalIntentReference'
        details:
          $ref: '#/components/schemas/OperationalIntentDetails'
    QgcPlan:
      type: object
      description: >-
        A QGroundControl `.plan` document, the request's mission with the detours spliced
        in: a NAV_WAYPOINT SimpleItem per detour point (frame and altitude of the leg it
        replaces), `doJumpId`s renumbered 1, 2, … with DO_JUMP targets following them,
        everything else copied verbatim; with no detour, the request's document unchanged
      required: [fileType, mission]
      properties:
        fileType:
          type: string
          enum: [Plan]
        mission:
          type: object
    GeoJsonAnswer:
      type: object
      description: >-
        The answer as an RFC 7946 FeatureCollection ([longitude, latitude], 7 decimals,
        closed counter-clockwise rings). Each feature's `kind` property says what it is:
        `global_path` and `path` (LineStrings), `waypoint` (Point with `index`, `t`, `time`, `source`),
        `obstacle` (as given, with `id`, `threat`, `motion`), `obstacle_predicted` (where
        a mover is at the UAV's closest approach, with `t`, `sigma_m`, `margin_m`),
        `window` (the flown stretch of a conflict window, with `obstacle_ids`,
        `generations`, `converged_at`, `stop_reason`) and `initial_detour`.
      required: [type, features]
      properties:
        type:
          type: string
          enum: [FeatureCollection]
        features:
          type: array
          items:
            type: object
    GeoPredictRequest:
      type: object
      additionalProperties: false
      required: [obstacles, times]
      properties:
        origin:
          $ref: '#/components/schemas/GeoPosition'
        epoch:
          $ref: '#/components/schemas/DateTime'
        obstacles:
          type: array
          items:
            $ref: '#/components/schemas/GeoObstacle'
        tracking:
          $ref: '#/components/schemas/Tracking'
        times:
          type: array
          description: Times to predict at, seconds after the epoch
          items:
            type: number
            minimum: -1000000000
            maximum: 1000000000
    GeoPredictedPoint:
      type: object
      additionalProperties: false
      required: [t, latitude_deg, longitude_deg, sigma_m]
      properties:
        t:
          type: number
        time:
          $ref: '#/components/schemas/DateTime'
        latitude_deg:
          type: number
        longitude_deg:
          type: number
        sigma_m:
          type: number
          description: 1-σ position uncertainty per axis, metres
    GeoObstaclePrediction:
      type: object
      additionalProperties: false
      required: [id, predicted]
      properties:
        id:
          type: string
        predicted:
          type: array
          items:
            $ref: '#/components/schemas/GeoPredictedPoint'
    GeoPredictResponse:
      type: object
      additionalProperties: false
      required: [origin, obstacles, local, warnings]
      properties:
        origin:
          $ref: '#/components/schemas/GeoPosition'
        epoch:
          $ref: '#/components/schemas/DateTime'
        obstacles:
          type: array
          items:
            $ref: '#/components/schemas/GeoObstaclePrediction'
        local:
          $ref: '#/components/schemas/PredictResponse'
        warnings:
          type: array
          items:
            type: string
