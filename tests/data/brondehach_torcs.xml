<?xml version="1.0" encoding="UTF-8"?>
<!DOCTYPE params SYSTEM "../../../src/libs/tgf/params.dtd">
<!-- Brondehach in TORCS track XML (version 4): the main track segments of TORCS 1.3.x's
     data/tracks/road/brondehach/brondehach.xml (names, types, lengths, arcs, radii), with the
     elevation written as z start / z end from each segment's grade; 13 m wide. A test fixture for
     `griplimit track import-torcs` (tests/track.rs). -->
<params name="Brondehach" type="param" mode="mw" version="1.5">
  <section name="Header">
    <attstr name="name" val="Brondehach"/>
    <attstr name="category" val="road"/>
    <attnum name="version" val="4"/>
  </section>
  <section name="Main Track">
    <attnum name="width" unit="m" val="13"/>
    <attnum name="profil steps length" unit="m" val="4"/>
    <attstr name="surface" val="asphalt2-lines"/>
    <section name="Track Segments">
      <section name="end_line">
        <attstr name="type" val="str"/>
        <attnum name="lg" unit="m" val="2.0"/>
        <attnum name="z start" unit="m" val="0.0000"/>
        <attnum name="z end" unit="m" val="0.0000"/>
      </section>
      <section name="straight48">
        <attstr name="type" val="str"/>
        <attnum name="lg" unit="m" val="84"/>
        <attnum name="z start" unit="m" val="0.0000"/>
        <attnum name="z end" unit="m" val="0.8400"/>
      </section>
      <section name="pit_exit">
        <attstr name="type" val="rgt"/>
        <attnum name="arc" unit="deg" val="8"/>
        <attnum name="radius" unit="m" val="306"/>
        <attnum name="end radius" unit="m" val="517"/>
        <attnum name="z start" unit="m" val="0.8400"/>
        <attnum name="z end" unit="m" val="1.7593"/>
      </section>
      <section name="curve66">
        <attstr name="type" val="rgt"/>
        <attnum name="arc" unit="deg" val="8"/>
        <attnum name="radius" unit="m" val="248"/>
        <attnum name="end radius" unit="m" val="108"/>
        <attnum name="z start" unit="m" val="1.7593"/>
        <attnum name="z end" unit="m" val="1.6350"/>
      </section>
      <section name="straight50">
        <attstr name="type" val="str"/>
        <attnum name="lg" unit="m" val="23"/>
        <attnum name="z start" unit="m" val="1.6350"/>
        <attnum name="z end" unit="m" val="1.4050"/>
      </section>
      <section name="curve67">
        <attstr name="type" val="rgt"/>
        <attnum name="arc" unit="deg" val="12"/>
        <attnum name="radius" unit="m" val="147"/>
        <attnum name="end radius" unit="m" val="144"/>
        <attnum name="z start" unit="m" val="1.4050"/>
        <attnum name="z end" unit="m" val="0.7956"/>
      </section>
      <section name="curve68">
        <attstr name="type" val="rgt"/>
        <attnum name="arc" unit="deg" val="24"/>
        <attnum name="radius" unit="m" val="111"/>
        <attnum name="end radius" unit="m" val="108"/>
        <attnum name="z start" unit="m" val="0.7956"/>
        <attnum name="z end" unit="m" val="-0.3511"/>
      </section>
      <section name="curve69">
        <attstr name="type" val="rgt"/>
        <attnum name="arc" unit="deg" val="38"/>
        <attnum name="radius" unit="m" val="40"/>
        <attnum name="end radius" unit="m" val="92"/>
        <attnum name="z start" unit="m" val="-0.3511"/>
        <attnum name="z end" unit="m" val="-2.1020"/>
      </section>
      <section name="curve70">
        <attstr name="type" val="rgt"/>
        <attnum name="arc" unit="deg" val="7"/>
        <attnum name="radius" unit="m" val="222"/>
        <attnum name="end radius" unit="m" val="179"/>
        <attnum name="z start" unit="m" val="-2.1020"/>
        <attnum name="z end" unit="m" val="-3.4493"/>
      </section>
      <section name="curve71">
        <attstr name="type" val="rgt"/>
        <attnum name="arc" unit="deg" val="13"/>
        <attnum name="radius" unit="m" val="199"/>
        <attnum name="end radius" unit="m" val="82"/>
        <attnum name="z start" unit="m" val="-3.4493"/>
        <attnum name="z end" unit="m" val="-5.6808"/>
      </section>
      <section name="straight52">
        <attstr name="type" val="str"/>
        <attnum name="lg" unit="m" val="50"/>
        <attnum name="z start" unit="m" val="-5.6808"/>
        <attnum name="z end" unit="m" val="-7.1808"/>
      </section>
      <section name="straight53">
        <attstr name="type" val="str"/>
        <attnum name="lg" unit="m" val="26"/>
        <attnum name="z start" unit="m" val="-7.1808"/>
        <attnum name="z end" unit="m" val="-6.6608"/>
      </section>
      <section name="curve72">
        <attstr name="type" val="rgt"/>
        <attnum name="arc" unit="deg" val="7.5"/>
        <attnum name="radius" unit="m" val="134"/>
        <attnum name="end radius" unit="m" val="238"/>
        <attnum name="z start" unit="m" val="-6.6608"/>
        <attnum name="z end" unit="m" val="-5.4434"/>
      </section>
      <section name="straight98">
        <attstr name="type" val="str"/>
        <attnum name="lg" unit="m" val="13"/>
        <attnum name="z start" unit="m" val="-5.4434"/>
        <attnum name="z end" unit="m" val="-4.4034"/>
      </section>
      <section name="straight54">
        <attstr name="type" val="str"/>
        <attnum name="lg" unit="m" val="37"/>
        <attnum name="z start" unit="m" val="-4.4034"/>
        <attnum name="z end" unit="m" val="-1.4434"/>
      </section>
      <section name="straight55">
        <attstr name="type" val="str"/>
        <attnum name="lg" unit="m" val="50"/>
        <attnum name="z start" unit="m" val="-1.4434"/>
        <attnum name="z end" unit="m" val="1.5566"/>
      </section>
      <section name="curve73">
        <attstr name="type" val="rgt"/>
        <attnum name="arc" unit="deg" val="35"/>
        <attnum name="radius" unit="m" val="56"/>
        <attnum name="end radius" unit="m" val="27"/>
        <attnum name="z start" unit="m" val="1.5566"/>
        <attnum name="z end" unit="m" val="2.5706"/>
      </section>
      <section name="curve108">
        <attstr name="type" val="rgt"/>
        <attnum name="arc" unit="deg" val="40"/>
        <attnum name="radius" unit="m" val="33"/>
        <attnum name="end radius" unit="m" val="33"/>
        <attnum name="z start" unit="m" val="2.5706"/>
        <attnum name="z end" unit="m" val="3.0314"/>
      </section>
      <section name="curve74">
        <attstr name="type" val="rgt"/>
        <attnum name="arc" unit="deg" val="50"/>
        <attnum name="radius" unit="m" val="33"/>
        <attnum name="end radius" unit="m" val="33"/>
        <attnum name="z start" unit="m" val="3.0314"/>
        <attnum name="z end" unit="m" val="1.8795"/>
      </section>
      <section name="curve75">
        <attstr name="type" val="rgt"/>
        <attnum name="arc" unit="deg" val="50"/>
        <attnum name="radius" unit="m" val="33"/>
        <attnum name="end radius" unit="m" val="43"/>
        <attnum name="z start" unit="m" val="1.8795"/>
        <attnum name="z end" unit="m" val="-1.1050"/>
      </section>
      <section name="straight56">
        <attstr name="type" val="str"/>
        <attnum name="lg" unit="m" val="50"/>
        <attnum name="z start" unit="m" val="-1.1050"/>
        <attnum name="z end" unit="m" val="-5.6050"/>
      </section>
      <section name="straight57">
        <attstr name="type" val="str"/>
        <attnum name="lg" unit="m" val="45"/>
        <attnum name="z start" unit="m" val="-5.6050"/>
        <attnum name="z end" unit="m" val="-9.6550"/>
      </section>
      <section name="curve76">
        <attstr name="type" val="lft"/>
        <attnum name="arc" unit="deg" val="22"/>
        <attnum name="radius" unit="m" val="105"/>
        <attnum name="end radius" unit="m" val="63"/>
        <attnum name="z start" unit="m" val="-9.6550"/>
        <attnum name="z end" unit="m" val="-10.9452"/>
      </section>
      <section name="straight58">
        <attstr name="type" val="str"/>
        <attnum name="lg" unit="m" val="49"/>
        <attnum name="z start" unit="m" val="-10.9452"/>
        <attnum name="z end" unit="m" val="-11.4352"/>
      </section>
      <section name="curve77">
        <attstr name="type" val="lft"/>
        <attnum name="arc" unit="deg" val="18"/>
        <attnum name="radius" unit="m" val="46"/>
        <attnum name="end radius" unit="m" val="43"/>
        <attnum name="z start" unit="m" val="-11.4352"/>
        <attnum name="z end" unit="m" val="-11.4352"/>
      </section>
      <section name="curve78">
        <attstr name="type" val="lft"/>
        <attnum name="arc" unit="deg" val="62"/>
        <attnum name="radius" unit="m" val="27"/>
        <attnum name="end radius" unit="m" val="40"/>
        <attnum name="z start" unit="m" val="-11.4352"/>
        <attnum name="z end" unit="m" val="-11.0727"/>
      </section>
      <section name="straight59">
        <attstr name="type" val="str"/>
        <attnum name="lg" unit="m" val="10"/>
        <attnum name="z start" unit="m" val="-11.0727"/>
        <attnum name="z end" unit="m" val="-10.8727"/>
      </section>
      <section name="straight60">
        <attstr name="type" val="str"/>
        <attnum name="lg" unit="m" val="65"/>
        <attnum name="z start" unit="m" val="-10.8727"/>
        <attnum name="z end" unit="m" val="-9.5727"/>
      </section>
      <section name="straight61">
        <attstr name="type" val="str"/>
        <attnum name="lg" unit="m" val="19"/>
        <attnum name="z start" unit="m" val="-9.5727"/>
        <attnum name="z end" unit="m" val="-9.1927"/>
      </section>
      <section name="curve80">
        <attstr name="type" val="lft"/>
        <attnum name="arc" unit="deg" val="12.5"/>
        <attnum name="radius" unit="m" val="322"/>
        <attnum name="end radius" unit="m" val="199"/>
        <attnum name="z start" unit="m" val="-9.1927"/>
        <attnum name="z end" unit="m" val="-7.4877"/>
      </section>
      <section name="straight62">
        <attstr name="type" val="str"/>
        <attnum name="lg" unit="m" val="50"/>
        <attnum name="z start" unit="m" val="-7.4877"/>
        <attnum name="z end" unit="m" val="-5.9877"/>
      </section>
      <section name="straight63">
        <attstr name="type" val="str"/>
        <attnum name="lg" unit="m" val="23"/>
        <attnum name="z start" unit="m" val="-5.9877"/>
        <attnum name="z end" unit="m" val="-5.4127"/>
      </section>
      <section name="curve81">
        <attstr name="type" val="lft"/>
        <attnum name="arc" unit="deg" val="30"/>
        <attnum name="radius" unit="m" val="413"/>
        <attnum name="end radius" unit="m" val="46"/>
        <attnum name="z start" unit="m" val="-5.4127"/>
        <attnum name="z end" unit="m" val="-2.4086"/>
      </section>
      <section name="curve82">
        <attstr name="type" val="lft"/>
        <attnum name="arc" unit="deg" val="23"/>
        <attnum name="radius" unit="m" val="137"/>
        <attnum name="end radius" unit="m" val="56"/>
        <attnum name="z start" unit="m" val="-2.4086"/>
        <attnum name="z end" unit="m" val="-1.4401"/>
      </section>
      <section name="curve83">
        <attstr name="type" val="lft"/>
        <attnum name="arc" unit="deg" val="40"/>
        <attnum name="radius" unit="m" val="53"/>
        <attnum name="end radius" unit="m" val="56"/>
        <attnum name="z start" unit="m" val="-1.4401"/>
        <attnum name="z end" unit="m" val="-0.2987"/>
      </section>
      <section name="curve84">
        <attstr name="type" val="lft"/>
        <attnum name="arc" unit="deg" val="47"/>
        <attnum name="radius" unit="m" val="56"/>
        <attnum name="end radius" unit="m" val="50"/>
        <attnum name="z start" unit="m" val="-0.2987"/>
        <attnum name="z end" unit="m" val="1.8751"/>
      </section>
      <section name="straight64">
        <attstr name="type" val="str"/>
        <attnum name="lg" unit="m" val="50"/>
        <attnum name="z start" unit="m" val="1.8751"/>
        <attnum name="z end" unit="m" val="5.3751"/>
      </section>
      <section name="straight65">
        <attstr name="type" val="str"/>
        <attnum name="lg" unit="m" val="81"/>
        <attnum name="z start" unit="m" val="5.3751"/>
        <attnum name="z end" unit="m" val="7.8051"/>
      </section>
      <section name="straight66">
        <attstr name="type" val="str"/>
        <attnum name="lg" unit="m" val="45"/>
        <attnum name="z start" unit="m" val="7.8051"/>
        <attnum name="z end" unit="m" val="7.8051"/>
      </section>
      <section name="curve85">
        <attstr name="type" val="rgt"/>
        <attnum name="arc" unit="deg" val="12.8"/>
        <attnum name="radius" unit="m" val="202"/>
        <attnum name="end radius" unit="m" val="192"/>
        <attnum name="z start" unit="m" val="7.8051"/>
        <attnum name="z end" unit="m" val="7.3650"/>
      </section>
      <section name="straight67">
        <attstr name="type" val="str"/>
        <attnum name="lg" unit="m" val="50"/>
        <attnum name="z start" unit="m" val="7.3650"/>
        <attnum name="z end" unit="m" val="6.3650"/>
      </section>
      <section name="straight68">
        <attstr name="type" val="str"/>
        <attnum name="lg" unit="m" val="91"/>
        <attnum name="z start" unit="m" val="6.3650"/>
        <attnum name="z end" unit="m" val="1.8150"/>
      </section>
      <section name="straight69">
        <attstr name="type" val="str"/>
        <attnum name="lg" unit="m" val="36"/>
        <attnum name="z start" unit="m" val="1.8150"/>
        <attnum name="z end" unit="m" val="0.3750"/>
      </section>
      <section name="straight70">
        <attstr name="type" val="str"/>
        <attnum name="lg" unit="m" val="32"/>
        <attnum name="z start" unit="m" val="0.3750"/>
        <attnum name="z end" unit="m" val="0.6950"/>
      </section>
      <section name="straight71">
        <attstr name="type" val="str"/>
        <attnum name="lg" unit="m" val="75"/>
        <attnum name="z start" unit="m" val="0.6950"/>
        <attnum name="z end" unit="m" val="3.6950"/>
      </section>
      <section name="straight72">
        <attstr name="type" val="str"/>
        <attnum name="lg" unit="m" val="65"/>
        <attnum name="z start" unit="m" val="3.6950"/>
        <attnum name="z end" unit="m" val="8.8950"/>
      </section>
      <section name="straight73">
        <attstr name="type" val="str"/>
        <attnum name="lg" unit="m" val="68"/>
        <attnum name="z start" unit="m" val="8.8950"/>
        <attnum name="z end" unit="m" val="13.6550"/>
      </section>
      <section name="curve86">
        <attstr name="type" val="rgt"/>
        <attnum name="arc" unit="deg" val="30"/>
        <attnum name="radius" unit="m" val="166"/>
        <attnum name="end radius" unit="m" val="111"/>
        <attnum name="z start" unit="m" val="13.6550"/>
        <attnum name="z end" unit="m" val="16.5558"/>
      </section>
      <section name="curve87">
        <attstr name="type" val="rgt"/>
        <attnum name="arc" unit="deg" val="30"/>
        <attnum name="radius" unit="m" val="105"/>
        <attnum name="end radius" unit="m" val="79"/>
        <attnum name="z start" unit="m" val="16.5558"/>
        <attnum name="z end" unit="m" val="17.5192"/>
      </section>
      <section name="curve88">
        <attstr name="type" val="rgt"/>
        <attnum name="arc" unit="deg" val="24.3"/>
        <attnum name="radius" unit="m" val="134"/>
        <attnum name="end radius" unit="m" val="92"/>
        <attnum name="z start" unit="m" val="17.5192"/>
        <attnum name="z end" unit="m" val="17.5192"/>
      </section>
      <section name="straight74">
        <attstr name="type" val="str"/>
        <attnum name="lg" unit="m" val="42"/>
        <attnum name="z start" unit="m" val="17.5192"/>
        <attnum name="z end" unit="m" val="16.6792"/>
      </section>
      <section name="straight75">
        <attstr name="type" val="str"/>
        <attnum name="lg" unit="m" val="110"/>
        <attnum name="z start" unit="m" val="16.6792"/>
        <attnum name="z end" unit="m" val="16.6792"/>
      </section>
      <section name="curve89">
        <attstr name="type" val="rgt"/>
        <attnum name="arc" unit="deg" val="4"/>
        <attnum name="radius" unit="m" val="770"/>
        <attnum name="end radius" unit="m" val="744"/>
        <attnum name="z start" unit="m" val="16.6792"/>
        <attnum name="z end" unit="m" val="17.4719"/>
      </section>
      <section name="curve90">
        <attstr name="type" val="rgt"/>
        <attnum name="arc" unit="deg" val="15"/>
        <attnum name="radius" unit="m" val="105"/>
        <attnum name="end radius" unit="m" val="53"/>
        <attnum name="z start" unit="m" val="17.4719"/>
        <attnum name="z end" unit="m" val="17.6787"/>
      </section>
      <section name="curve91">
        <attstr name="type" val="rgt"/>
        <attnum name="arc" unit="deg" val="20"/>
        <attnum name="radius" unit="m" val="37"/>
        <attnum name="end radius" unit="m" val="50"/>
        <attnum name="z start" unit="m" val="17.6787"/>
        <attnum name="z end" unit="m" val="17.5269"/>
      </section>
      <section name="curve92">
        <attstr name="type" val="rgt"/>
        <attnum name="arc" unit="deg" val="18"/>
        <attnum name="radius" unit="m" val="43"/>
        <attnum name="end radius" unit="m" val="30"/>
        <attnum name="z start" unit="m" val="17.5269"/>
        <attnum name="z end" unit="m" val="17.3549"/>
      </section>
      <section name="straight77">
        <attstr name="type" val="str"/>
        <attnum name="lg" unit="m" val="29"/>
        <attnum name="z start" unit="m" val="17.3549"/>
        <attnum name="z end" unit="m" val="16.7749"/>
      </section>
      <section name="straight78">
        <attstr name="type" val="str"/>
        <attnum name="lg" unit="m" val="50"/>
        <attnum name="z start" unit="m" val="16.7749"/>
        <attnum name="z end" unit="m" val="15.7749"/>
      </section>
      <section name="curve93">
        <attstr name="type" val="rgt"/>
        <attnum name="arc" unit="deg" val="33.2"/>
        <attnum name="radius" unit="m" val="95"/>
        <attnum name="end radius" unit="m" val="37"/>
        <attnum name="z start" unit="m" val="15.7749"/>
        <attnum name="z end" unit="m" val="14.0539"/>
      </section>
      <section name="straight79">
        <attstr name="type" val="str"/>
        <attnum name="lg" unit="m" val="50"/>
        <attnum name="z start" unit="m" val="14.0539"/>
        <attnum name="z end" unit="m" val="9.5539"/>
      </section>
      <section name="straight80">
        <attstr name="type" val="str"/>
        <attnum name="lg" unit="m" val="62"/>
        <attnum name="z start" unit="m" val="9.5539"/>
        <attnum name="z end" unit="m" val="8.3139"/>
      </section>
      <section name="curve94">
        <attstr name="type" val="rgt"/>
        <attnum name="arc" unit="deg" val="26.3"/>
        <attnum name="radius" unit="m" val="153"/>
        <attnum name="end radius" unit="m" val="124"/>
        <attnum name="z start" unit="m" val="8.3139"/>
        <attnum name="z end" unit="m" val="12.1284"/>
      </section>
      <section name="straight81">
        <attstr name="type" val="str"/>
        <attnum name="lg" unit="m" val="39"/>
        <attnum name="z start" unit="m" val="12.1284"/>
        <attnum name="z end" unit="m" val="14.8584"/>
      </section>
      <section name="straight82">
        <attstr name="type" val="str"/>
        <attnum name="lg" unit="m" val="42"/>
        <attnum name="z start" unit="m" val="14.8584"/>
        <attnum name="z end" unit="m" val="17.1684"/>
      </section>
      <section name="curve95">
        <attstr name="type" val="rgt"/>
        <attnum name="arc" unit="deg" val="53"/>
        <attnum name="radius" unit="m" val="20"/>
        <attnum name="end radius" unit="m" val="20"/>
        <attnum name="z start" unit="m" val="17.1684"/>
        <attnum name="z end" unit="m" val="17.7234"/>
      </section>
      <section name="curve96">
        <attstr name="type" val="lft"/>
        <attnum name="arc" unit="deg" val="16"/>
        <attnum name="radius" unit="m" val="66"/>
        <attnum name="end radius" unit="m" val="43"/>
        <attnum name="z start" unit="m" val="17.7234"/>
        <attnum name="z end" unit="m" val="18.0278"/>
      </section>
      <section name="curve97">
        <attstr name="type" val="lft"/>
        <attnum name="arc" unit="deg" val="16"/>
        <attnum name="radius" unit="m" val="37"/>
        <attnum name="end radius" unit="m" val="20"/>
        <attnum name="z start" unit="m" val="18.0278"/>
        <attnum name="z end" unit="m" val="18.1118"/>
      </section>
      <section name="straight84">
        <attstr name="type" val="str"/>
        <attnum name="lg" unit="m" val="19"/>
        <attnum name="z start" unit="m" val="18.1118"/>
        <attnum name="z end" unit="m" val="17.7318"/>
      </section>
      <section name="curve98">
        <attstr name="type" val="rgt"/>
        <attnum name="arc" unit="deg" val="46"/>
        <attnum name="radius" unit="m" val="63"/>
        <attnum name="end radius" unit="m" val="95"/>
        <attnum name="z start" unit="m" val="17.7318"/>
        <attnum name="z end" unit="m" val="17.7318"/>
      </section>
      <section name="straight85">
        <attstr name="type" val="str"/>
        <attnum name="lg" unit="m" val="45"/>
        <attnum name="z start" unit="m" val="17.7318"/>
        <attnum name="z end" unit="m" val="15.9318"/>
      </section>
      <section name="straight86">
        <attstr name="type" val="str"/>
        <attnum name="lg" unit="m" val="16"/>
        <attnum name="z start" unit="m" val="15.9318"/>
        <attnum name="z end" unit="m" val="15.2918"/>
      </section>
      <section name="straight87">
        <attstr name="type" val="str"/>
        <attnum name="lg" unit="m" val="32"/>
        <attnum name="z start" unit="m" val="15.2918"/>
        <attnum name="z end" unit="m" val="14.0118"/>
      </section>
      <section name="curve99">
        <attstr name="type" val="lft"/>
        <attnum name="arc" unit="deg" val="40"/>
        <attnum name="radius" unit="m" val="82"/>
        <attnum name="end radius" unit="m" val="37"/>
        <attnum name="z start" unit="m" val="14.0118"/>
        <attnum name="z end" unit="m" val="13.1810"/>
      </section>
      <section name="curve100">
        <attstr name="type" val="lft"/>
        <attnum name="arc" unit="deg" val="54"/>
        <attnum name="radius" unit="m" val="43"/>
        <attnum name="end radius" unit="m" val="37"/>
        <attnum name="z start" unit="m" val="13.1810"/>
        <attnum name="z end" unit="m" val="13.5580"/>
      </section>
      <section name="straight88">
        <attstr name="type" val="str"/>
        <attnum name="lg" unit="m" val="42"/>
        <attnum name="z start" unit="m" val="13.5580"/>
        <attnum name="z end" unit="m" val="13.5580"/>
      </section>
      <section name="straight89">
        <attstr name="type" val="str"/>
        <attnum name="lg" unit="m" val="23"/>
        <attnum name="z start" unit="m" val="13.5580"/>
        <attnum name="z end" unit="m" val="13.5580"/>
      </section>
      <section name="straight90">
        <attstr name="type" val="str"/>
        <attnum name="lg" unit="m" val="50"/>
        <attnum name="z start" unit="m" val="13.5580"/>
        <attnum name="z end" unit="m" val="13.0580"/>
      </section>
      <section name="straight91">
        <attstr name="type" val="str"/>
        <attnum name="lg" unit="m" val="62"/>
        <attnum name="z start" unit="m" val="13.0580"/>
        <attnum name="z end" unit="m" val="11.8180"/>
      </section>
      <section name="straight92">
        <attstr name="type" val="str"/>
        <attnum name="lg" unit="m" val="62"/>
        <attnum name="z start" unit="m" val="11.8180"/>
        <attnum name="z end" unit="m" val="9.9580"/>
      </section>
      <section name="straight93">
        <attstr name="type" val="str"/>
        <attnum name="lg" unit="m" val="39"/>
        <attnum name="z start" unit="m" val="9.9580"/>
        <attnum name="z end" unit="m" val="8.7880"/>
      </section>
      <section name="straight94">
        <attstr name="type" val="str"/>
        <attnum name="lg" unit="m" val="50"/>
        <attnum name="z start" unit="m" val="8.7880"/>
        <attnum name="z end" unit="m" val="7.2880"/>
      </section>
      <section name="straight95">
        <attstr name="type" val="str"/>
        <attnum name="lg" unit="m" val="55"/>
        <attnum name="z start" unit="m" val="7.2880"/>
        <attnum name="z end" unit="m" val="6.7380"/>
      </section>
      <section name="curve101">
        <attstr name="type" val="rgt"/>
        <attnum name="arc" unit="deg" val="30"/>
        <attnum name="radius" unit="m" val="50"/>
        <attnum name="end radius" unit="m" val="72"/>
        <attnum name="z start" unit="m" val="6.7380"/>
        <attnum name="z end" unit="m" val="6.0992"/>
      </section>
      <section name="curve102">
        <attstr name="type" val="rgt"/>
        <attnum name="arc" unit="deg" val="20"/>
        <attnum name="radius" unit="m" val="53"/>
        <attnum name="end radius" unit="m" val="153"/>
        <attnum name="z start" unit="m" val="6.0992"/>
        <attnum name="z end" unit="m" val="5.3801"/>
      </section>
      <section name="curve103">
        <attstr name="type" val="rgt"/>
        <attnum name="arc" unit="deg" val="20"/>
        <attnum name="radius" unit="m" val="86.2"/>
        <attnum name="end radius" unit="m" val="127"/>
        <attnum name="z start" unit="m" val="5.3801"/>
        <attnum name="z end" unit="m" val="4.6359"/>
      </section>
      <section name="curve104">
        <attstr name="type" val="rgt"/>
        <attnum name="arc" unit="deg" val="20"/>
        <attnum name="radius" unit="m" val="127"/>
        <attnum name="end radius" unit="m" val="371"/>
        <attnum name="z start" unit="m" val="4.6359"/>
        <attnum name="z end" unit="m" val="2.0284"/>
      </section>
      <section name="curve105">
        <attstr name="type" val="rgt"/>
        <attnum name="arc" unit="deg" val="10"/>
        <attnum name="radius" unit="m" val="248"/>
        <attnum name="end radius" unit="m" val="244"/>
        <attnum name="z start" unit="m" val="2.0284"/>
        <attnum name="z end" unit="m" val="1.5990"/>
      </section>
      <section name="pit_entry">
        <attstr name="type" val="rgt"/>
        <attnum name="arc" unit="deg" val="35.4"/>
        <attnum name="radius" unit="m" val="142.1"/>
        <attnum name="end radius" unit="m" val="176"/>
        <attnum name="z start" unit="m" val="1.5990"/>
        <attnum name="z end" unit="m" val="2.5817"/>
      </section>
      <section name="straight96">
        <attstr name="type" val="str"/>
        <attnum name="lg" unit="m" val="3.8"/>
        <attnum name="z start" unit="m" val="2.5817"/>
        <attnum name="z end" unit="m" val="2.5817"/>
      </section>
      <section name="pit_start">
        <attstr name="type" val="str"/>
        <attnum name="lg" unit="m" val="100"/>
        <attnum name="z start" unit="m" val="2.5817"/>
        <attnum name="z end" unit="m" val="0.5817"/>
      </section>
      <section name="pit_end">
        <attstr name="type" val="str"/>
        <attnum name="lg" unit="m" val="80"/>
        <attnum name="z start" unit="m" val="0.5817"/>
        <attnum name="z end" unit="m" val="0.5817"/>
      </section>
    </section>
  </section>
</params>
