//! A bounded load test on loopback: rounds of 500 requests from 16 concurrent clients, valid and
//! invalid mixed. Every valid answer is compared with a direct library call, every invalid one
//! must be refused with the right status, the server must survive, and its memory (this
//! process's VmRSS: the server runs on a thread here) must not grow round after round.

use std::io::{Read, Write};
use std::net::{SocketAddr, TcpStream};
use std::time::Duration;

const CSTR: &str = "0.0646/((s-1.1772)*(s^2+10.51*s+29.26))*exp(-0.25*s)";

/// One HTTP/1.1 request (`Connection: close`); returns the status and the body.
fn request(addr: SocketAddr, method: &str, path: &str, host: &str, body: &str) -> (u16, String) {
    let mut s = TcpStream::connect(addr).unwrap();
    s.set_read_timeout(Some(Duration::from_secs(120))).unwrap();
    let head = format!(
        "{method} {path} HTTP/1.1\r\nHost: {host}\r\nContent-Type: application/json\r\n\
         Content-Length: {}\r\nConnection: close\r\n\r\n",
        body.len()
    );
    s.write_all(head.as_bytes()).unwrap();
    let _ = s.write_all(body.as_bytes()); // an oversize body may be cut off by the server
    let mut raw = Vec::new();
    let _ = s.read_to_end(&mut raw);
    let text = String::from_utf8_lossy(&raw).into_owned();
    let (headers, rest) = text.split_once("\r\n\r\n").unwrap_or((&text, ""));
    let status = headers
        .split_whitespace()
        .nth(1)
        .and_then(|c| c.parse().ok())
        .unwrap_or(0);
    let body = if headers
        .to_ascii_lowercase()
        .contains("transfer-encoding: chunked")
    {
        dechunk(rest)
    } else {
        rest.to_string()
    };
    (status, body)
}

fn dechunk(mut s: &str) -> String {
    let mut out = String::new();
    while let Some((len, rest)) = s.split_once("\r\n") {
        let n = usize::from_str_radix(len.trim(), 16).unwrap_or(0);
        if n == 0 || rest.len() < n {
            break;
        }
        out.push_str(&rest[..n]);
        s = rest[n..].trim_start_matches("\r\n");
    }
    out
}

fn rss_kib() -> u64 {
    std::fs::read_to_string("/proc/self/status")
        .unwrap()
        .lines()
        .find_map(|l| l.strip_prefix("VmRSS:"))
        .and_then(|v| v.trim().trim_end_matches("kB").trim().parse().ok())
        .unwrap()
}

fn static_body(k: f64) -> String {
    serde_json::json!({
        "plant": {"form": "expression", "text": CSTR},
        "controller": {"kind": "static", "gain": k},
        "seq": 7,
    })
    .to_string()
}

/// What request `i` is, and what it must answer.
enum Case {
    Valid(f64),
    BadPlant,
    BadJson,
    BadGain,
    ForeignHost,
    ForeignOrigin,
    Oversize,
    Page,
}

fn case(i: usize) -> Case {
    match i % 10 {
        0..=4 => Case::Valid(500.0 + 50.0 * (i % 11) as f64),
        5 => Case::BadPlant,
        6 => Case::BadJson,
        7 => match i % 3 {
            0 => Case::BadGain,
            1 => Case::ForeignHost,
            _ => Case::ForeignOrigin,
        },
        8 => Case::Oversize,
        _ => Case::Page,
    }
}

fn run_one(addr: SocketAddr, i: usize, expected: &dyn Fn(f64) -> f64) {
    let host = format!("127.0.0.1:{}", addr.port());
    match case(i) {
        Case::Valid(k) => {
            let (st, body) = request(addr, "POST", "/api/evaluate", &host, &static_body(k));
            assert_eq!(st, 200, "{body}");
            let v: serde_json::Value = serde_json::from_str(&body).unwrap();
            let a = v["verdict"]["spectral_abscissa"].as_f64().unwrap();
            let want = expected(k);
            assert!(
                (a - want).abs() < 1e-9 * (1.0 + want.abs()),
                "k = {k}: {a} vs {want}"
            );
            assert_eq!(v["verdict"]["stable"].as_bool(), Some(want < 0.0));
            assert_eq!(v["seq"].as_u64(), Some(7));
        }
        Case::BadPlant => {
            let b = serde_json::json!({
                "plant": {"form": "expression", "text": "1/(s-1"},
                "controller": {"kind": "static", "gain": 1.0},
            });
            let (st, body) = request(addr, "POST", "/api/evaluate", &host, &b.to_string());
            assert_eq!(st, 400);
            let v: serde_json::Value = serde_json::from_str(&body).unwrap();
            assert_eq!(
                v["error"].as_str(),
                Some(
                    delaystab::lti::parse_plant("1/(s-1")
                        .unwrap_err()
                        .to_string()
                        .as_str()
                )
            );
            assert_eq!(v["field"], "plant");
        }
        Case::BadJson => {
            let (st, _) = request(addr, "POST", "/api/evaluate", &host, "{\"plant\": [");
            assert_eq!(st, 400);
        }
        Case::BadGain => {
            let b = static_body(1e300);
            let (st, body) = request(addr, "POST", "/api/evaluate", &host, &b);
            assert_eq!(st, 400, "{body}");
        }
        Case::ForeignHost => {
            let (st, _) = request(
                addr,
                "POST",
                "/api/evaluate",
                "rebind.example:80",
                &static_body(600.0),
            );
            assert_eq!(st, 403);
        }
        Case::ForeignOrigin => {
            let mut s = TcpStream::connect(addr).unwrap();
            let b = static_body(600.0);
            let head = format!(
                "POST /api/evaluate HTTP/1.1\r\nHost: {host}\r\nOrigin: http://evil.example\r\n\
                 Content-Type: application/json\r\nContent-Length: {}\r\nConnection: close\r\n\r\n{b}",
                b.len()
            );
            s.write_all(head.as_bytes()).unwrap();
            let mut raw = String::new();
            let _ = s.read_to_string(&mut raw);
            assert!(raw.starts_with("HTTP/1.1 403"), "{raw}");
        }
        Case::Oversize => {
            let b = format!("{{\"pad\": \"{}\"}}", "x".repeat(64 * 1024));
            let (st, _) = request(addr, "POST", "/api/evaluate", &host, &b);
            assert_eq!(st, 413);
        }
        Case::Page => {
            let (st, body) = request(addr, "GET", "/", &host, "");
            assert_eq!(st, 200);
            assert!(body.contains("delaystab designer"));
        }
    }
}

#[test]
fn rounds_of_requests_sixteen_clients_no_leak() {
    let addr = delaystab_designer::spawn(delaystab_designer::ServeOptions::default()).unwrap();
    let plant = delaystab::lti::parse_plant(CSTR).unwrap();
    // Direct library calls: the answer every valid request must reproduce.
    let table: Vec<(f64, f64)> = (0..11)
        .map(|j| {
            let k = 500.0 + 50.0 * j as f64;
            (
                k,
                delaystab::stability::roots::spectral_abscissa(&plant, k).unwrap(),
            )
        })
        .collect();
    let expected = move |k: f64| {
        table
            .iter()
            .find(|(kk, _)| *kk == k)
            .map(|(_, a)| *a)
            .unwrap()
    };
    let clients = 16;
    let round = |total: usize| {
        std::thread::scope(|s| {
            for c in 0..clients {
                let expected = &expected;
                s.spawn(move || {
                    for i in (c..total).step_by(clients) {
                        run_one(addr, i, expected);
                    }
                });
            }
        })
    };
    // A leak is judged by growth across rounds, not by an absolute size (which depends on the
    // allocator's arenas): after a warm-up round (caches filled, worker and blocking threads
    // started, per-thread arenas grown), a leak of even 1 kB per request grows VmRSS by
    // ≥ ROUND kB in *every* round, whereas arena growth settles. The smallest growth over the
    // measured rounds must stay below that.
    const ROUND: usize = 500;
    const ROUNDS: usize = 6;
    round(ROUND);
    let mut rss = vec![rss_kib()];
    let start = std::time::Instant::now();
    for _ in 0..ROUNDS {
        round(ROUND);
        rss.push(rss_kib());
    }
    let elapsed = start.elapsed();
    // The server is still up and answers correctly.
    run_one(addr, 0, &expected);
    let growth: Vec<u64> = rss.windows(2).map(|w| w[1].saturating_sub(w[0])).collect();
    eprintln!(
        "load: {} requests, {clients} clients in {:.2} s; VmRSS after each round {rss:?} kB, growth {growth:?} kB",
        ROUND * ROUNDS,
        elapsed.as_secs_f64()
    );
    let least = growth.iter().copied().min().unwrap_or(0);
    assert!(
        least < ROUND as u64,
        "VmRSS grew in every round (at least {least} kB per {ROUND} requests): a leak; {rss:?}"
    );
}
