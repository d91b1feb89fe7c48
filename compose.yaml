# The wary stack: one Zenoh router and one container per service, all from the image that
# ./Dockerfile builds.
#
#   docker compose up              # the stack, wall-clock at 5 Hz, in turtlebot3_world
#   docker compose -f compose.yaml -f compose.local.yaml up --build
#                                  # the same where no image registry can be reached
#                                  # (compose.local.yaml says what it needs)
#   wary up                        # the same services as local processes (no Docker needed):
#                                  # it reads the commands, environment and depends_on below
#
# Every service connects to the router (NAV_CONNECT) and listens on its own container
# address (NAV_LISTEN) so that peers, which learn each other's locators from the router,
# can connect directly: a zenoh 1.10 router does not forward between two peers.
# Healthchecks ask the service's status queryable (`python -m common.health NAME`), and
# depends_on waits for them, so the sim starts ticking only once its consumers listen. A
# check listens on a loopback port of its own: the service holds NAV_LISTEN's.
#
# Security (mutual TLS, an identity per service, every service a client of the router, an
# ACL denying by default): the override compose.secure.yaml (python -m common.secure first),
# `wary up --secure` locally; "Security" in docs/reliability.md.

x-service: &service
  image: wary:latest
  environment: &environment
    NAV_ROBOT: tb3
    NAV_CONNECT: tcp/zenoh:7447
    NAV_LISTEN: tcp/0.0.0.0:7448
  depends_on: &on-router
    zenoh:
      condition: service_started
  restart: unless-stopped
  stop_grace_period: 5s

x-health: &health
  interval: 5s
  timeout: 5s
  retries: 12
  start_period: 30s

# The CA bundle of a TLS-intercepting proxy that the image build sits behind (Dockerfile):
# WARY_CA_BUNDLE=/etc/ssl/certs/ca-certificates.crt docker compose build. Empty by default.
secrets:
  ca_bundle:
    file: ${WARY_CA_BUNDLE:-/dev/null}

services:
  zenoh:
    image: eclipse/zenoh:1.10.2
    command: ["--listen", "tcp/0.0.0.0:7447", "--no-multicast-scouting"]
    # compose.secure.yaml replaces this command with `--config` and the router.json5 that
    # `python -m common.secure` writes (TLS only, the ACL).
    ports:
      - "7447:7447"
    restart: unless-stopped

  # The MC-dropout policy: scan -> (v, w, u). The model is the shipped driver, models/driver.pt
  # (models/README.md). u is the reference estimator (the learned error estimate: the command's
  # gap to the model file's reference network and MC spread, with the novelty step the card
  # sets; docs/uncertainty.md), with the familiarity beside it, chosen by
  # `wary calibrate` (README, "Does u know ..."); every model `wary train`, `wary dagger` and the
  # trainer write carries a reference network. The service's own default is the contract's
  # MC-dropout u.
  policy:
    <<: *service
    # The one service that builds wary:latest, which every other service runs: compose
    # builds and exports an image once per service that has a build section.
    build:
      context: .
      secrets: [ca_bundle]
    command: ["python", "-m", "services.policy", "--uncertainty", "reference"]
    healthcheck: {<<: *health, test: ["CMD", "python", "-m", "common.health", "policy", "--listen", "tcp/127.0.0.1:0"]}

  # The LiDAR risk monitor: scan -> R (footprint profile by default).
  safety:
    <<: *service
    command: ["python", "-m", "services.safety"]
    healthcheck: {<<: *health, test: ["CMD", "python", "-m", "common.health", "safety", "--listen", "tcp/127.0.0.1:0"]}

  # The decision matrix: policy x risk -> cmd_vel, or a stop when either is late.
  arbiter:
    <<: *service
    command: ["python", "-m", "services.arbiter", "--mode", "full"]
    healthcheck: {<<: *health, test: ["CMD", "python", "-m", "common.health", "arbiter", "--listen", "tcp/127.0.0.1:0"]}

  # The scripted expert: labels every scan (the robot does not follow it unless the sim
  # is started with --drive expert).
  expert:
    <<: *service
    command: ["python", "-m", "services.expert"]
    healthcheck: {<<: *health, test: ["CMD", "python", "-m", "common.health", "expert", "--listen", "tcp/127.0.0.1:0"]}

  # The black box: every nav/** message into runs/<start time>.mcap.
  recorder:
    <<: *service
    command: ["python", "-m", "services.recorder", "--out", "/data/runs"]
    volumes:
      - ./runs:/data/runs
    stop_grace_period: 10s
    healthcheck: {<<: *health, test: ["CMD", "python", "-m", "common.health", "recorder", "--listen", "tcp/127.0.0.1:0"]}

  # Training jobs on request (nav/tb3/trainer/train); each model is written to runs/models/
  # and announced on nav/model. A policy container swaps to it only where it sees the same
  # path: give it this volume too.
  trainer:
    <<: *service
    command: ["python", "-m", "services.trainer", "--out", "runs/models"]
    volumes:
      - ./runs/models:/app/runs/models
      - ./data:/app/data
    healthcheck: {<<: *health, test: ["CMD", "python", "-m", "common.health", "trainer", "--listen", "tcp/127.0.0.1:0"]}

  # The robot and its world; it starts ticking once everyone who consumes its scans is up.
  sim:
    <<: *service
    command: ["python", "-m", "services.sim", "--world", "turtlebot3_world", "--drive", "cmd_vel"]
    healthcheck: {<<: *health, test: ["CMD", "python", "-m", "common.health", "sim", "--listen", "tcp/127.0.0.1:0"]}
    depends_on:
      <<: *on-router
      policy: {condition: service_healthy}
      safety: {condition: service_healthy}
      arbiter: {condition: service_healthy}
      expert: {condition: service_healthy}
      recorder: {condition: service_healthy}
