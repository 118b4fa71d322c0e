# Needs Docker Compose v2 (`docker compose`): the top-level `name` and `depends_on` conditions such as
# service_completed_successfully are Compose-spec features that the old docker-compose v1 lacks.
# The lab on PostgreSQL with any number of simulation workers:
#   STRIDELAB_WORKER_TOKEN=sl_$(openssl rand -hex 24) docker compose up --scale worker=8
# `init` migrates, creates the first admin (password printed once, saved in the var volume) and
# registers the worker token; workers reach the server over HTTP only (no database credentials).
# The server runs 4 uvicorn processes on the one database (`stridelab serve --processes 4`); each
# holds a pool of up to 30 connections and 10 for claims, hence PostgreSQL's max_connections of 200.
name: stridelab

x-stridelab-image: &image
  build: .
  image: stridelab:latest

services:
  db:
    image: postgres:15
    command: ["postgres", "-c", "max_connections=200"]
    environment:
      POSTGRES_USER: stridelab
      POSTGRES_PASSWORD: stridelab
      POSTGRES_DB: stridelab
    volumes:
      - pgdata:/var/lib/postgresql/data
    healthcheck:
      test: ["CMD", "pg_isready", "-U", "stridelab"]
      interval: 2s
      retries: 30

  init:
    <<: *image
    command: ["stridelab", "bootstrap"]
    environment:
      STRIDELAB_DATABASE_URL: postgresql+psycopg://stridelab:stridelab@db:5432/stridelab
      STRIDELAB_VAR_DIR: /var/stridelab
      STRIDELAB_WORKER_TOKEN: ${STRIDELAB_WORKER_TOKEN:?set STRIDELAB_WORKER_TOKEN=sl_<48 random hex>}
    volumes:
      - var:/var/stridelab
    depends_on:
      db:
        condition: service_healthy

  server:
    <<: *image
    command: ["stridelab", "serve", "--host", "0.0.0.0", "--port", "8000", "--processes", "4"]
    environment:
      STRIDELAB_DATABASE_URL: postgresql+psycopg://stridelab:stridelab@db:5432/stridelab
      STRIDELAB_VAR_DIR: /var/stridelab
      # Clients reach the server directly here, so no forwarded header is believed. Behind a
      # proxy, name its address (docs/server.md, Limits), e.g. STRIDELAB_FORWARDED_ALLOW_IPS: 172.18.0.5
      STRIDELAB_FORWARDED_ALLOW_IPS: ""
    volumes:
      - var:/var/stridelab
    ports:
      - "8000:8000"
    depends_on:
      init:
        condition: service_completed_successfully
    healthcheck:
      # readiness: the database is reachable and takes writes (liveness is /api/health)
      test: ["CMD", "python", "-c", "import httpx; httpx.get('http://127.0.0.1:8000/api/health/ready').raise_for_status()"]
      interval: 2s
      retries: 30

  worker:
    <<: *image
    command: ["stridelab", "worker", "--server", "http://server:8000"]
    environment:
      STRIDELAB_WORKER_TOKEN: ${STRIDELAB_WORKER_TOKEN:?set STRIDELAB_WORKER_TOKEN}
    stop_grace_period: 30s
    depends_on:
      server:
        condition: service_healthy

volumes:
  pgdata:
  var:
