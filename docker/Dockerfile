# Loadmaster: one image for the supervisor, the vehicle agents and the other subcommands.
# Build from the repository root: docker build -f docker/Dockerfile -t loadmaster .
FROM python:3.11-slim

ENV PYTHONDONTWRITEBYTECODE=1 \
    PYTHONUNBUFFERED=1 \
    PIP_NO_CACHE_DIR=1 \
    PIP_DISABLE_PIP_VERSION_CHECK=1

# mosquitto: the MQTT broker VDA 5050 vehicles talk through (the compose file's broker)
RUN apt-get update \
    && apt-get install -y --no-install-recommends mosquitto \
    && rm -rf /var/lib/apt/lists/*

WORKDIR /app
COPY . .
# The same install as .ci/wheel_check (a non-editable wheel, pinned by constraints.txt); maps/
# and orders/ also stay in /app so the services can name them by path.
RUN pip install . --constraint constraints.txt \
    && useradd --create-home --uid 10001 loadmaster \
    && mkdir /data \
    && chown loadmaster /data

USER loadmaster
EXPOSE 8000 7000 1883
ENTRYPOINT ["loadmaster"]
CMD ["--help"]
