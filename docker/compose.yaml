# Loadmaster on one host: the supervisor, four vehicle agents, an MQTT broker for VDA 5050
# vehicles and a one-shot order poster.
# Run from the repository root: docker compose -f docker/compose.yaml up --build
# Then open http://localhost:8000/ and watch the S1 orders being loaded.
# The supervisor listens on all interfaces, so writes need the api token: set
# LOADMASTER_API_TOKEN in the environment or an .env file (the default is for the demo only).
name: loadmaster

x-api-token: &api-token
  LOADMASTER_API_TOKEN: ${LOADMASTER_API_TOKEN:-loadmaster-demo-token}

x-agent: &agent
  image: loadmaster:latest
  depends_on:
    supervisor:
      condition: service_started
  restart: unless-stopped
  stop_grace_period: 5s

services:
  supervisor:
    build:
      context: ..
      dockerfile: docker/Dockerfile
    image: loadmaster:latest
    command:
      - serve
      - --map=/app/maps/vmac2011.mif
      - --host=0.0.0.0
      - --http-port=8000
      - --tcp-port=7000
      - --db=/data/loadmaster.db
      - --speed=10
      - --mqtt=broker:1883
    environment: *api-token
    depends_on:
      broker:
        condition: service_started
    ports:
      - "8000:8000"
    volumes:
      - supervisor-data:/data
    healthcheck:
      test:
        - CMD
        - python
        - -c
        - import urllib.request; urllib.request.urlopen('http://127.0.0.1:8000/status', timeout=2)
      interval: 2s
      timeout: 3s
      retries: 30
      start_period: 5s
    restart: unless-stopped

  broker:
    # VDA 5050 vehicles publish to uagv/v2/<manufacturer>/<serial>/... here (port 1883 is
    # published for vehicles outside compose); mosquitto from Debian, in the same image
    image: loadmaster:latest
    entrypoint: [mosquitto, -c, /app/docker/mosquitto.conf]
    ports:
      - "1883:1883"
    restart: unless-stopped

  agv-1:
    <<: *agent
    command: [agent, --id, agv-1, --supervisor, supervisor:7000, --map, /app/maps/vmac2011.mif, --dock, Dock-1]

  agv-2:
    <<: *agent
    command: [agent, --id, agv-2, --supervisor, supervisor:7000, --map, /app/maps/vmac2011.mif, --dock, Dock-2]

  agv-3:
    <<: *agent
    command: [agent, --id, agv-3, --supervisor, supervisor:7000, --map, /app/maps/vmac2011.mif, --dock, Dock-3]

  agv-4:
    <<: *agent
    command: [agent, --id, agv-4, --supervisor, supervisor:7000, --map, /app/maps/vmac2011.mif, --dock, Dock-4]

  orders:
    image: loadmaster:latest
    depends_on:
      supervisor:
        condition: service_healthy
    restart: "no"
    environment: *api-token
    entrypoint:
      - python
      - -c
      - |
        import os, pathlib, sys, urllib.request
        token = os.environ["LOADMASTER_API_TOKEN"]
        for path in sorted(pathlib.Path("/app/orders/s1").glob("*.xml")):
            request = urllib.request.Request(
                "http://supervisor:8000/orders",
                data=path.read_bytes(),
                headers={"Content-Type": "application/xml", "Authorization": f"Bearer {token}"},
                method="POST",
            )
            with urllib.request.urlopen(request, timeout=10) as answer:
                print(path.name, answer.status)
                if answer.status != 201:
                    sys.exit(1)

volumes:
  supervisor-data:
