<?xml version="1.0" encoding="UTF-8"?>
<add>
    <tlLogic id="218" type="static" programID="utopia" offset="0">
        <phase duration="44" state="rrrGGGgrrrrGGGGgrGGG" minDur="22" maxDur="85"/>
        <phase duration="3" state="rrrGGGgrrrryyyyyrGGG" minDur="3" maxDur="3"/>
        <phase duration="2" state="rrrGGGGrrrrrrrrrrGGG" minDur="2" maxDur="2"/>
        <phase duration="3" state="rrryyyyrrrrrrrrrrGGG" minDur="3" maxDur="3"/>
        <phase duration="2" state="rrrrrrrrrrrrrrrrrGGG" minDur="2" maxDur="2"/>
        <phase duration="3" state="rrrrrrrrrrrrrrrrrGGG" minDur="3" maxDur="3"/>
        <phase duration="2" state="rrrrrrrrrrrrrrrrrGGG" minDur="2" maxDur="2"/>
        <phase duration="21" state="GGgrrrrGGGgrrrrrgGGG" minDur="15" maxDur="42"/>
        <phase duration="5" state="GGgrrrrGGGgrrrrrgGGG" minDur="5" maxDur="5"/>
        <phase duration="3" state="yyyrrrryyyyrrrrryGGG" minDur="3" maxDur="3"/>
        <phase duration="2" state="rrrrrrrrrrrrrrrrrGGG" minDur="2" maxDur="2"/>
    </tlLogic>
    <tlLogic id="219" type="static" programID="utopia" offset="0">
        <phase duration="36" state="GrrrrrrrrrrGGGGGGgrrrGGgrrrr"/>
        <phase duration="6" state="GrrrrrrrrrrGGGGGGgrrrGGgrrrr"/>
        <phase duration="3" state="yrrrrrrrrrrGGGyyyyrrryyyrrrr"/>
        <phase duration="3" state="rrrrrrrrrrrGGGrrrrrrrrrrrrrr"/>
        <phase duration="9" state="rrrGGGrrrrrGGGrrrrGGgrrrGGGg"/>
        <phase duration="3" state="rrrGGGgrrrryyyrrrrGGgrrrGGGg"/>
        <phase duration="3" state="rrrGGGGrrrrrrrrrrrGGgrrrGGGg"/>
        <phase duration="3" state="rrrGGGGrrrrrrrrrrrGGgrrrGGGg"/>
        <phase duration="3" state="rrrGGGGrrrrrrrrrrryyyrrryyyy"/>
        <phase duration="3" state="rrrGGGGrrrrrrrrrrrrrrrrrrrrr"/>
        <phase duration="3" state="rrryyyyrrrrrrrrGGgrrrGGgrrrr"/>
        <phase duration="3" state="rrrrrrrrrrrrrrrGGgrrrGGgrrrr"/>
        <phase duration="9" state="GGGrrrrGGrrrrrrGGgrrrGGgrrrr"/>
        <phase duration="6" state="GGGrrrrGGrrrrrrGGgrrrGGgrrrr"/>
        <phase duration="3" state="yyyrrrrGGrrrrrryyyrrryyyrrrr"/>
        <phase duration="3" state="rrrrrrrGGrrrrrrrrrrrrrrrrrrr"/>
        <phase duration="6" state="rrrrrrrGGGGrrrrrrrGGgrrrGGGg"/>
        <phase duration="6" state="rrrrrrrGGGGrrrrrrrGGgrrrGGGg"/>
        <phase duration="6" state="rrrrrrrGGGGrrrrrrrGGgrrrGGGg"/>
        <phase duration="3" state="rrrrrrryyyyrrrrrrryyyrrryyyy"/>
        <phase duration="3" state="rrrrrrrrrrrrrrrrrrrrrrrrrrrr"/>
    </tlLogic>
    <tlLogic id="220" type="static" programID="utopia" offset="0">
        <phase duration="9" state="rrrrGG" minDur="9" maxDur="9"/>
        <phase duration="3" state="rrrrGG" minDur="3" maxDur="3"/>
        <phase duration="2" state="rrrrGG" minDur="2" maxDur="2"/>
        <phase duration="3" state="rrrrGG" minDur="3" maxDur="3"/>
        <phase duration="2" state="rrrrGG" minDur="2" maxDur="2"/>
        <phase duration="3" state="rrrrGG" minDur="3" maxDur="3"/>
        <phase duration="23" state="rrrrGG" minDur="3" maxDur="69"/>
        <phase duration="3" state="rrrrGG" minDur="3" maxDur="3"/>
        <phase duration="3" state="rrrryy" minDur="3" maxDur="3"/>
        <phase duration="2" state="rrrrrr" minDur="2" maxDur="2"/>
        <phase duration="5" state="GGGGrr" minDur="5" maxDur="5"/>
        <phase duration="3" state="GGGGrr" minDur="3" maxDur="3"/>
        <phase duration="2" state="GGGGrr" minDur="2" maxDur="2"/>
        <phase duration="3" state="GGGGrr" minDur="3" maxDur="3"/>
        <phase duration="2" state="GGGGrr" minDur="2" maxDur="2"/>
        <phase duration="12" state="GGGGrr" minDur="12" maxDur="12"/>
        <phase duration="5" state="GGGGrr" minDur="5" maxDur="5"/>
        <phase duration="3" state="yyyyrr" minDur="3" maxDur="3"/>
        <phase duration="2" state="rrrrrr" minDur="2" maxDur="2"/>
    </tlLogic>
    <tlLogic id="230" type="static" programID="utopia" offset="0">
        <phase duration="18" state="GGGrrrrrrrrrrrrGGG" minDur="15" maxDur="36"/>
        <phase duration="3" state="GGGrrrrrrrrrrrrGGG" minDur="3" maxDur="3"/>
        <phase duration="3" state="yyyrrrrrrrrrrrrGGG" minDur="3" maxDur="3"/>
        <phase duration="3" state="rrrrrrrrrrrrrrryyy" minDur="3" maxDur="3"/>
        <phase duration="2" state="rrrrrrrrrrrrrrrrrr" minDur="2" maxDur="2"/>
        <phase duration="18" state="rrrrrrrGGGGrrrrrrr" minDur="9" maxDur="60"/>
        <phase duration="6" state="rrrrrrrGGGGrrrrrrr" minDur="6" maxDur="6"/>
        <phase duration="3" state="rrrrrrryyyyrrrrrrr" minDur="3" maxDur="3"/>
        <phase duration="3" state="rrrrrrrrrrrrrrrrrr" minDur="3" maxDur="3"/>
        <phase duration="50" state="rrrGGGgrrrrGGGgrrr" minDur="14" maxDur="77"/>
        <phase duration="3" state="rrrGGGgrrrrGGGgrrr" minDur="3" maxDur="3"/>
        <phase duration="5" state="rrrGGGgrrrrGGGgrrr" minDur="5" maxDur="5"/>
        <phase duration="1" state="rrrGGGgrrrrGGGgrrr" minDur="1" maxDur="1"/>
        <phase duration="3" state="rrryyyyrrrryyyyrrr" minDur="3" maxDur="3"/>
        <phase duration="4" state="GGGrrrrrrrrrrrrrrr" minDur="4" maxDur="4"/>
    </tlLogic>
    <tlLogic id="231" type="static" programID="utopia" offset="0">
        <phase duration="45" state="rrrrGGggrrrGGGgGGGgrrrGGrrrrrrGGGGGgGGgggrrr" minDur="12" maxDur="82"/>
        <phase duration="5" state="rrrrGGggrrrGGGgGGGgrrrGGrrrrrrGGGGGgGGgggrrr" minDur="5" maxDur="5"/>
        <phase duration="3" state="rrrrGGggrrryyyyGGGgrrrGGrrrrrryyyyyyGGgggrrr" minDur="3" maxDur="3"/>
        <phase duration="2" state="rrrrGGGGrrrrrrrGGGgrrrGGrrrrrrrrrrrrGGGGGrrr" minDur="2" maxDur="2"/>
        <phase duration="3" state="rrrryyyyrrrrrrrGGGgrrryyrrrrrrrrrrrryyyyyrrr" minDur="3" maxDur="3"/>
        <phase duration="2" state="rrrrrrrrrrrrrrrGGGGrrrrrrrrrrrrrrrrrrrrrrrrr" minDur="2" maxDur="2"/>
        <phase duration="4" state="GGGGrrrrGggrrrrGGGGrrrrrGggggGrrrrrrrrrrrGGg" minDur="4" maxDur="4"/>
        <phase duration="3" state="GGGGrrrrGggrrrryyyyrrrrrGggggGrrrrrrrrrrrGGg" minDur="3" maxDur="3"/>
        <phase duration="2" state="GGGGrrrrGggrrrrrrrrrrrrrGggggGrrrrrrrrrrrGGg" minDur="2" maxDur="2"/>
        <phase duration="9" state="GGGGrrrrGggrrrrrrrrGGGrrGggggGrrrrrrrrrrrGGg" minDur="9" maxDur="23"/>
        <phase duration="3" state="yyyyrrrrGggrrrrrrrrGGGrrGggggGrrrrrrrrrrrGGg" minDur="3" maxDur="3"/>
        <phase duration="2" state="rrrrrrrrGGGrrrrrrrrGGGrrGggggGrrrrrrrrrrrGGg" minDur="2" maxDur="2"/>
        <phase duration="3" state="rrrrrrrryyyrrrrrrrrGGGrryyyyyyrrrrrrrrrrryyy" minDur="3" maxDur="3"/>
        <phase duration="2" state="rrrrrrrrrrrrrrrrrrrGGGrrrrrrrrrrrrrrrrrrrrrr" minDur="2" maxDur="2"/>
        <phase duration="3" state="rrrrGGggrrrGGGgrrrryyyrrrrrrrrrrrrrrrrrrrrrr" minDur="3" maxDur="3"/>
        <phase duration="3" state="rrrrGGggrrrGGGgrrrrrrrrrrrrrrrGGGGGgGGgggrrr" minDur="3" maxDur="3"/>
        <phase duration="2" state="rrrrGGggrrrGGGgGGGgrrrGGrrrrrrGGGGGgGGgggrrr" minDur="2" maxDur="2"/>
    </tlLogic>
    <tlLogic id="232" type="static" programID="utopia" offset="0">
        <phase duration="41" state="GGgGGGGgrrrGG" minDur="21" maxDur="81"/>
        <phase duration="5" state="GGgGGGGgrrrGG" minDur="5" maxDur="5"/>
        <phase duration="3" state="GGgGGyyyrrryy" minDur="3" maxDur="3"/>
        <phase duration="2" state="GGgGGrrrrrrrr" minDur="2" maxDur="2"/>
        <phase duration="9" state="GGgGGrrrGGGrr" minDur="7" maxDur="22"/>
        <phase duration="3" state="yyyyyrrrGGGrr" minDur="3" maxDur="3"/>
        <phase duration="2" state="rrrrrrrrGGGrr" minDur="2" maxDur="2"/>
        <phase duration="7" state="rrrrrrrrGGGrr" minDur="2" maxDur="19"/>
        <phase duration="3" state="rrrrrrrrGGGrr" minDur="3" maxDur="3"/>
        <phase duration="2" state="rrrrrrrryyyrr" minDur="2" maxDur="2"/>
        <phase duration="1" state="rrrrrrrryyyrr" minDur="1" maxDur="1"/>
        <phase duration="2" state="rrrrrrrrrrrrr" minDur="2" maxDur="2"/>
        <phase duration="2" state="rrrrrGGgrrrGG" minDur="2" maxDur="2"/>
        <phase duration="5" state="rrrrrGGgrrrGG" minDur="5" maxDur="5"/>
        <phase duration="3" state="rrrrrGGgrrrGG" minDur="3" maxDur="3"/>
    </tlLogic>
    <tlLogic id="233" type="static" programID="utopia" offset="0">
        <phase duration="49" state="rrGGGgrrrrGG" minDur="24" maxDur="69"/>
        <phase duration="6" state="rrGGGgrrrrGG" minDur="6" maxDur="6"/>
        <phase duration="4" state="rryyyyrrrryy" minDur="4" maxDur="4"/>
        <phase duration="2" state="rrrrrrrrrrrr" minDur="2" maxDur="2"/>
        <phase duration="35" state="GGrrrrGGGgrr" minDur="3" maxDur="60"/>
        <phase duration="9" state="GGrrrrGGGgrr" minDur="9" maxDur="9"/>
        <phase duration="4" state="yyrrrryyyyrr" minDur="4" maxDur="4"/>
        <phase duration="2" state="rrrrrrrrrrrr" minDur="2" maxDur="2"/>
    </tlLogic>
    <tlLogic id="282" type="static" programID="utopia" offset="0">
        <phase duration="21" state="GGgrrrGGgrrr" minDur="6" maxDur="75"/>
        <phase duration="6" state="GGgrrrGGgrrr" minDur="6" maxDur="6"/>
        <phase duration="3" state="yyyrrryyyrrr" minDur="3" maxDur="3"/>
        <phase duration="3" state="rrrrrrrrrrrr" minDur="3" maxDur="3"/>
        <phase duration="15" state="rrrGGgrrrGGg" minDur="9" maxDur="48"/>
        <phase duration="9" state="rrrGGgrrrGGg" minDur="9" maxDur="9"/>
        <phase duration="3" state="rrryyyrrryyy" minDur="3" maxDur="3"/>
        <phase duration="3" state="rrrrrrrrrrrr" minDur="3" maxDur="3"/>
    </tlLogic>
</add>

