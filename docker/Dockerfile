# Loadmaster: one image for the supervisor, the vehicle agents and the other subcommands.
# Build from the repository root: docker build -f docker/Dockerfile -t loadmaster .
FROM python:3.11-slim

ENV PYTHONDONTWRITEBYTECODE=1 \
    PYTHONUNBUFFERED=1 \
    PIP_NO_CACHE_DIR=1 \
    PIP_DISABLE_PIP_VERSION_CHECK=1

WORKDIR /app
COPY . .
# The same install step as on a workstation; maps/ and orders/ stay in /app for the services.
RUN pip install . \
    && useradd --create-home --uid 10001 loadmaster \
    && mkdir /data \
    && chown loadmaster /data

USER loadmaster
EXPOSE 8000 7000
ENTRYPOINT ["loadmaster"]
CMD ["--help"]
