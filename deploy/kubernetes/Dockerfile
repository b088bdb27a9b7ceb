# The skelarm image for sweep-job.yaml and merge-job.yaml: Debian 12 with skelarm built by the
# top README's set-up command ("Set up and run"). From the repository's root:
#   docker build -f deploy/kubernetes/Dockerfile -t registry.example.org/skelarm:debian12 .
FROM debian:12
WORKDIR /src
COPY . .
# The README's command (its runtime libraries — EGL/OSMesa, libzip, fonts — come with the same
# packages; skelarm loads them with dlopen), then skelarm on PATH and the apt lists dropped.
RUN apt-get update \
 && xargs -a .ci/debian-packages.txt apt-get install -y --no-install-recommends \
 && cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release \
 && cmake --build build -j2 --target skelarm \
 && install -m 755 build/tools/skelarm /usr/local/bin/skelarm \
 && rm -rf /var/lib/apt/lists/*
# The manifests give the command; this is only for `docker run IMAGE --help`.
ENTRYPOINT ["skelarm"]
