#!/usr/bin/env bash
# A throw-away certificate authority for tests and local use, never for a
# real fleet: DIR/ca.pem (+ ca.key), a server certificate for localhost /
# 127.0.0.1 / ::1 (server.pem, server.key) and a client certificate
# (client.pem, client.key), all signed by it, valid for 7 days.
# Usage: deploy/make-test-ca.sh DIR [SERVER_NAME ...]
set -euo pipefail
dir=${1:?usage: deploy/make-test-ca.sh DIR [SERVER_NAME ...]}
shift
names=("localhost" "$@")
mkdir -p "$dir"
cd "$dir"
san="IP:127.0.0.1,IP:::1"
for name in "${names[@]}"; do san="$san,DNS:$name"; done

openssl req -x509 -newkey rsa:2048 -nodes -days 7 -subj "/CN=objmem test CA" \
  -keyout ca.key -out ca.pem 2>/dev/null
sign() {  # NAME SUBJECT EXTENSIONS
  openssl req -newkey rsa:2048 -nodes -subj "$2" -keyout "$1.key" \
    -out "$1.csr" 2>/dev/null
  openssl x509 -req -in "$1.csr" -CA ca.pem -CAkey ca.key -CAcreateserial \
    -days 7 -extfile <(printf '%s\n' "$3") -out "$1.pem" 2>/dev/null
  rm -f "$1.csr"
}
sign server "/CN=localhost" "subjectAltName=$san
extendedKeyUsage=serverAuth"
sign client "/CN=objmem test client" "extendedKeyUsage=clientAuth"
chmod 600 ./*.key
echo "$dir: ca.pem server.pem server.key client.pem client.key"
