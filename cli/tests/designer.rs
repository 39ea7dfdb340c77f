//! `delaystab designer`: bad plants exit 2 before serving; the server prints its URL, serves
//! the embedded page on loopback, and warns on stderr when told to listen elsewhere.

use std::io::{BufRead, BufReader, Read, Write};
use std::process::{Command, Stdio};

const BIN: &str = env!("CARGO_BIN_EXE_delaystab");

#[test]
fn bad_plant_exits_2_with_nothing_on_stdout() {
    let out = Command::new(BIN)
        .args(["designer", "1/(s-1", "--no-open", "--port", "0"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(out.stdout.is_empty());
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(
        err.contains("parse error at position") && err.ends_with('\n'),
        "{err}"
    );
}

/// Starts the designer, reads the URL line, fetches `/`, stops it; returns (URL, stderr).
fn serve_once(extra: &[&str]) -> (String, String, String) {
    let mut child = Command::new(BIN)
        .args([
            "designer",
            "--third-order",
            "0.0646,1.1772,0.97,5.4,0.25",
            "--no-open",
        ])
        .args(extra)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut line = String::new();
    BufReader::new(child.stdout.take().unwrap())
        .read_line(&mut line)
        .unwrap();
    let url = line
        .split_whitespace()
        .find(|w| w.starts_with("http://"))
        .unwrap_or_default()
        .to_string();
    let host = url
        .trim_start_matches("http://")
        .trim_end_matches('/')
        .to_string();
    let mut page = String::new();
    if let Ok(mut s) = std::net::TcpStream::connect(&host) {
        let _ = write!(
            s,
            "GET /api/config HTTP/1.1\r\nHost: {host}\r\nConnection: close\r\n\r\n"
        );
        let _ = s.read_to_string(&mut page);
    }
    let _ = child.kill();
    let _ = child.wait();
    let mut err = String::new();
    let _ = child.stderr.take().unwrap().read_to_string(&mut err);
    (url, page, err)
}

#[test]
fn serves_on_loopback_and_prints_the_url() {
    let (url, page, err) = serve_once(&["--port", "0"]);
    assert!(url.starts_with("http://127.0.0.1:"), "{url}");
    assert!(page.starts_with("HTTP/1.1 200"), "{page}");
    // The plant given on the command line is the page's first plant.
    assert!(
        page.contains("third_order") && page.contains("0.0646,1.1772"),
        "{page}"
    );
    assert!(!err.contains("warning"), "{err}");
}

#[test]
fn listening_elsewhere_warns() {
    let (_, _, err) = serve_once(&["--port", "0", "--listen", "0.0.0.0"]);
    assert!(err.contains("warning: listening on 0.0.0.0"), "{err}");
}
