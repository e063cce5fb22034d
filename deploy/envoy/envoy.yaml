# Envoy in front of a posestream-server fleet, the equivalent of
# deploy/nginx/posestream.conf: a RING_HASH cluster over the headless Service's
# pods, hashed on the x-session-id header, with active gRPC health checks so that a
# draining replica (NOT_SERVING) leaves the ring before it exits.
# Not validated here: Debian 12 has no envoy package.
static_resources:
  listeners:
    - name: grpc
      address:
        socket_address: {address: 0.0.0.0, port_value: 50060}
      filter_chains:
        - filters:
            - name: envoy.filters.network.http_connection_manager
              typed_config:
                "@type": type.googleapis.com/envoy.extensions.filters.network.http_connection_manager.v3.HttpConnectionManager
                stat_prefix: posestream
                codec_type: HTTP2
                stream_idle_timeout: 3600s
                route_config:
                  virtual_hosts:
                    - name: posestream
                      domains: ["*"]
                      routes:
                        - match: {prefix: "/"}
                          route:
                            cluster: posestream
                            timeout: 0s  # Track streams last as long as the video
                            hash_policy:
                              - header: {header_name: x-session-id}
                            retry_policy:
                              retry_on: connect-failure,refused-stream,unavailable
                              num_retries: 2
                http_filters:
                  - name: envoy.filters.http.router
                    typed_config:
                      "@type": type.googleapis.com/envoy.extensions.filters.http.router.v3.Router
  clusters:
    - name: posestream
      type: STRICT_DNS
      dns_lookup_family: V4_ONLY
      lb_policy: RING_HASH
      ring_hash_lb_config: {minimum_ring_size: 1024}
      typed_extension_protocol_options:
        envoy.extensions.upstreams.http.v3.HttpProtocolOptions:
          "@type": type.googleapis.com/envoy.extensions.upstreams.http.v3.HttpProtocolOptions
          explicit_http_config:
            http2_protocol_options: {}
      health_checks:
        - timeout: 1s
          interval: 2s
          unhealthy_threshold: 1
          healthy_threshold: 1
          grpc_health_check: {}
      load_assignment:
        cluster_name: posestream
        endpoints:
          - lb_endpoints:
              - endpoint:
                  address:
                    socket_address: {address: posestream.default.svc.cluster.local, port_value: 50051}
