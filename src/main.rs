fn main() {
    let t = griplimit::track::Track::load(std::path::Path::new(&std::env::args().nth(1).unwrap()));
    match t {
        Ok(t) => {
            println!("{} {:.2} m corners {} closure {:.3} deg {:.3} m", t.name, t.length_m, t.corner_sequence(), t.closure_heading_error_rad.to_degrees(), t.closure_position_error_m);
            let ch = t.mesh_chunks();
            println!("chunks {} tris {}", ch.len(), ch.iter().map(|c| c.triangles.len()).sum::<usize>());
        }
        Err(e) => println!("error: {e}"),
    }
}
